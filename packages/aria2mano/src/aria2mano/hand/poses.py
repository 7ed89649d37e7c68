"""Named finger poses (flat, fist, pinch) for pictures, demos and tests.

Poses are given as (twist, spread, bend) angles in each joint's anatomical frame, so they read
the same on either hand and on any shape; the pinch closes the thumb onto the index tip by a
small optimisation inside the anatomical limits.
"""

from __future__ import annotations

import math

import torch

from aria2mano.errors import InputError
from aria2mano.geometry.rotations import matrix_from_euler_xyz
from aria2mano.hand.anatomy import LIMITS_DEG
from aria2mano.hand.layer import ManoLayer

POSE_NAMES = ("flat", "fist", "pinch")
_D = math.pi / 180.0


def _euler_table(per_joint: dict[int, tuple[float, float, float]]) -> torch.Tensor:
    table = torch.zeros(15, 3, dtype=torch.float64)
    for j, angles in per_joint.items():
        table[j - 1] = torch.tensor(angles, dtype=torch.float64) * _D
    return table


def _fingers(mcp: float, pip: float, dip: float, joints=(1, 4, 7, 10)) -> dict:
    out = {}
    for j in joints:
        out[j], out[j + 1], out[j + 2] = (0, 0, mcp), (0, 0, pip), (0, 0, dip)
    return out


def euler_to_local(euler: torch.Tensor, frames: torch.Tensor, side: str) -> torch.Tensor:
    """(..., 15, 3) (twist, spread, bend) -> (..., 15, 3, 3) local MANO rotations."""
    if side == "left":
        euler = euler * euler.new_tensor([-1.0, -1.0, 1.0])
    frames = frames.to(euler.dtype)
    return frames @ matrix_from_euler_xyz(euler) @ frames.transpose(-1, -2)


def named_pose(name: str, layer: ManoLayer, frames: torch.Tensor, betas: torch.Tensor) -> torch.Tensor:
    """(15, 3, 3) local finger rotations of the named pose for a hand of shape ``betas`` (10,)."""
    side = layer.side
    if name == "flat":
        return euler_to_local(torch.zeros(15, 3, dtype=torch.float64), frames, side)
    if name == "fist":
        table = _fingers(80, 90, 65)
        table.update({13: (20, 35, 30), 14: (0, 0, 55), 15: (0, 0, 60)})
        return euler_to_local(_euler_table(table), frames, side)
    if name == "pinch":
        return _pinch(layer, frames, betas)
    raise InputError(f"pose: expected one of {', '.join(POSE_NAMES)}, got {name!r}")


def _pinch(layer: ManoLayer, frames: torch.Tensor, betas: torch.Tensor) -> torch.Tensor:
    """Curl the other fingers lightly; solve thumb and index angles (inside their limits) so
    that the two tips meet, staying close to a moderate index flexion."""
    others = _euler_table(_fingers(25, 35, 20, joints=(4, 10, 7)))
    moving = (1, 2, 3, 13, 14, 15)
    lim = torch.tensor([LIMITS_DEG[j] for j in moving], dtype=torch.float64) * _D
    lo, hi = lim[..., 0], lim[..., 1]
    preferred = _euler_table(_fingers(35, 45, 25, joints=(1,)))[:3]
    z = torch.zeros(len(moving), 3, dtype=torch.float64, requires_grad=True)
    opt = torch.optim.LBFGS([z], max_iter=100, line_search_fn="strong_wolfe")
    b = betas.to(layer.v_template.dtype)[None]
    rows = [j - 1 for j in moving]

    def pose_of(zz: torch.Tensor) -> torch.Tensor:
        euler = others.clone()
        euler[rows] = lo + (hi - lo) * torch.sigmoid(zz)  # stays inside the limits
        return euler_to_local(euler, frames, layer.side)

    def closure() -> torch.Tensor:
        opt.zero_grad()
        euler = lo + (hi - lo) * torch.sigmoid(z)
        lm = layer(b, None, pose_of(z).to(b.dtype)[None]).landmarks[0]
        loss = ((lm[4] - lm[8]) ** 2).sum() + 1e-5 * ((euler[:3] - preferred) ** 2).sum()
        loss.backward()
        return loss

    opt.step(closure)
    return pose_of(z.detach())
