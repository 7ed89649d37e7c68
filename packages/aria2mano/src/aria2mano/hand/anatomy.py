"""The anatomy prior on finger rotations, with manotorch's semantics.

Each local joint rotation R_j is expressed in that joint's template anatomical frame
A_j = [b u l] (columns: twist axis b along the incoming bone toward the wrist, spread axis u,
bend axis l), computed once on the template at beta = 0. The XYZ Euler angles of A_j^T R_j A_j
are (twist, spread, bend); each is penalised by a linear hinge (radians) outside its limit and
the result is averaged over the batch and the 15 joints.

For a left hand, twist and spread are mirrored before the limits apply so that both sides share
one table.
"""

from __future__ import annotations

import math

import numpy as np
import torch

from aria2mano.geometry.rotations import euler_xyz_from_matrix
from aria2mano.hand.landmarks import MANO_PARENTS

# (twist, spread, bend) limits in degrees as (lower, upper); finger MCP/PIP/DIP and thumb.
_FINGER_MCP = ((0, 0), (-5, 5), (0, 90))
_FINGER_PIP = ((0, 0), (0, 0), (0, 90))
_FINGER_DIP = ((0, 0), (0, 0), (0, 90))
LIMITS_DEG: dict[int, tuple[tuple[float, float], ...]] = {
    1: _FINGER_MCP,
    2: _FINGER_PIP,
    3: _FINGER_DIP,  # index
    4: _FINGER_MCP,
    5: _FINGER_PIP,
    6: _FINGER_DIP,  # middle
    7: _FINGER_MCP,
    8: _FINGER_PIP,
    9: _FINGER_DIP,  # pinky
    10: _FINGER_MCP,
    11: _FINGER_PIP,
    12: _FINGER_DIP,  # ring
    13: ((-45, 45), (-15, 45), (0, 45)),  # thumb CMC
    14: ((0, 0), (-10, 10), (0, 90)),  # thumb MCP
    15: ((0, 0), (0, 0), (0, 90)),  # thumb IP
}

THUMB_JOINTS = (13, 14, 15)


def anatomy_frames(rest_joints: np.ndarray, side: str = "right") -> np.ndarray:
    """(15, 3, 3) frames A_j = [b u l] (as columns) for MANO joints 1..15.

    ``rest_joints`` are the 16 template joints at beta = 0 and zero pose (metres).
    """
    frames = np.zeros((15, 3, 3))
    sign = 1.0 if side == "right" else -1.0
    for j in range(1, 16):
        b = rest_joints[MANO_PARENTS[j]] - rest_joints[j]
        b = b / np.linalg.norm(b)
        up = np.array([sign, 1.0, 1.0]) if j in THUMB_JOINTS else np.array([0.0, 1.0, 0.0])
        ax_l = np.cross(b, up)
        ax_l /= np.linalg.norm(ax_l)
        ax_u = np.cross(ax_l, b)
        ax_u /= np.linalg.norm(ax_u)
        frames[j - 1] = np.stack([b, ax_u, ax_l], axis=1)
    return frames


def joint_euler_angles(
    finger_rotations: torch.Tensor, frames: torch.Tensor, side: str = "right"
) -> torch.Tensor:
    """(B, 15, 3, 3) local rotations -> (B, 15, 3) (twist, spread, bend) in radians.

    Left hands have twist and spread negated so they read like a right hand's.
    """
    m = frames.transpose(-1, -2) @ finger_rotations @ frames
    euler = euler_xyz_from_matrix(m)
    if side == "left":
        euler = euler * euler.new_tensor([-1.0, -1.0, 1.0])
    return euler


def limit_tensors(dtype: torch.dtype, device: torch.device) -> tuple[torch.Tensor, torch.Tensor]:
    table = torch.tensor([LIMITS_DEG[j] for j in range(1, 16)], dtype=dtype, device=device)
    table = table * (math.pi / 180.0)
    return table[..., 0], table[..., 1]  # lower (15, 3), upper (15, 3)


def anatomy_penalty(euler: torch.Tensor) -> torch.Tensor:
    """(B, 15, 3) Euler angles -> (B, 15) hinge penalties (radians), summed over the 3 axes."""
    lower, upper = limit_tensors(euler.dtype, euler.device)
    over = torch.relu(euler - upper) + torch.relu(lower - euler)
    # Angles this small are numerical noise at the limit 0; ignore them as manotorch does.
    over = over * (euler.abs() > 1e-6)
    return over.sum(-1)


def anatomy_loss(finger_rotations: torch.Tensor, frames: torch.Tensor, side: str = "right") -> torch.Tensor:
    """Mean hinge penalty over batch and joints (a scalar, radians)."""
    return anatomy_penalty(joint_euler_angles(finger_rotations, frames, side)).mean()
