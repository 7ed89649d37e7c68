"""The anatomy prior: frames, zero inside the limits, growth outside, a hand-computed value."""

from __future__ import annotations

import itertools
import math

import numpy as np
import torch

from aria2mano.hand.anatomy import LIMITS_DEG, anatomy_frames, anatomy_loss, joint_euler_angles
from aria2mano.hand.layer import ManoLayer
from aria2mano.hand.model_file import ManoModel
from aria2mano.hand.poses import euler_to_local, named_pose


def loss_of(euler: torch.Tensor, frames: torch.Tensor, side: str = "right") -> torch.Tensor:
    return anatomy_loss(euler_to_local(euler, frames, side), frames, side)


def test_frames_are_rotations(right: ManoModel, frames_right: torch.Tensor) -> None:
    f = frames_right.numpy()
    np.testing.assert_allclose(f @ f.transpose(0, 2, 1), np.broadcast_to(np.eye(3), f.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(f), 1.0, atol=1e-12)
    # Twist axis points from each joint back toward its parent (toward the wrist).
    j = right.rest_joints()
    b = j[[0, 1, 2]] - j[[1, 2, 3]]
    np.testing.assert_allclose(f[:3, :, 0], b / np.linalg.norm(b, axis=1, keepdims=True), atol=1e-12)


def test_positive_bend_flexes_toward_the_palm(layer64: ManoLayer, frames_right: torch.Tensor) -> None:
    """The palm faces -y: bending every index joint by +60 deg moves the tip to -y and inward."""
    euler = torch.zeros(15, 3, dtype=torch.float64)
    euler[0:3, 2] = math.radians(60)
    out = layer64(None, None, euler_to_local(euler, frames_right, "right")[None])
    flat = layer64()
    tip, tip0 = out.landmarks[0, 8], flat.landmarks[0, 8]
    assert tip[1] < tip0[1] - 0.03  # toward the palm
    assert tip[0] > tip0[0] + 0.03  # back toward the wrist


def test_zero_on_flat_hand_and_named_poses(layer64: ManoLayer, frames_right: torch.Tensor) -> None:
    flat = torch.eye(3, dtype=torch.float64).expand(1, 15, 3, 3)
    assert anatomy_loss(flat, frames_right).item() == 0.0
    for name in ("flat", "fist", "pinch"):
        rot = named_pose(name, layer64, frames_right, torch.zeros(10, dtype=torch.float64))
        assert anatomy_loss(rot[None], frames_right).item() < 1e-9, name


def test_zero_inside_limits(frames_right: torch.Tensor) -> None:
    g = torch.Generator().manual_seed(0)
    lim = torch.tensor([LIMITS_DEG[j] for j in range(1, 16)], dtype=torch.float64) * math.pi / 180
    u = torch.rand(256, 15, 3, generator=g, dtype=torch.float64) * 0.98 + 0.01
    euler = lim[..., 0] + u * (lim[..., 1] - lim[..., 0])
    assert loss_of(euler, frames_right).item() < 1e-9


def test_round_trip_of_joint_angles(frames_right: torch.Tensor) -> None:
    g = torch.Generator().manual_seed(1)
    euler = (torch.rand(64, 15, 3, generator=g, dtype=torch.float64) - 0.5) * 1.5
    back = joint_euler_angles(euler_to_local(euler, frames_right, "right"), frames_right, "right")
    assert (back - euler).abs().max() < 1e-10


def test_grows_with_hyperextension(frames_right: torch.Tensor) -> None:
    values = []
    for angle in np.linspace(0.0, -1.2, 7):
        euler = torch.zeros(15, 3, dtype=torch.float64)
        euler[:12, 2] = angle  # every finger joint bent backwards
        values.append(loss_of(euler, frames_right).item())
    assert values[0] == 0.0
    assert all(b > a for a, b in itertools.pairwise(values))
    # Linear hinge: 12 joints x |angle| / 15 joints.
    assert math.isclose(values[-1], 12 * 1.2 / 15, rel_tol=1e-9)


def test_hand_computed_value(frames_right: torch.Tensor) -> None:
    euler = torch.zeros(15, 3, dtype=torch.float64)
    euler[0] = torch.tensor([0.1, -0.2, 1.8], dtype=torch.float64)  # index MCP: twist, spread, bend
    euler[12] = torch.tensor([-1.0, 0.9, -0.1], dtype=torch.float64)  # thumb CMC
    d = math.pi / 180
    index_mcp = 0.1 + (0.2 - 5 * d) + (1.8 - 90 * d)
    thumb_cmc = (1.0 - 45 * d) + (0.9 - 45 * d) + 0.1
    expected = (index_mcp + thumb_cmc) / 15
    assert math.isclose(loss_of(euler, frames_right).item(), expected, rel_tol=1e-9)


def test_left_hand_reads_like_right(left: ManoModel, frames_right: torch.Tensor) -> None:
    frames_left = torch.as_tensor(anatomy_frames(left.rest_joints(), "left"))
    g = torch.Generator().manual_seed(2)
    euler = (torch.rand(32, 15, 3, generator=g, dtype=torch.float64) - 0.5) * 1.2
    assert math.isclose(
        loss_of(euler, frames_left, "left").item(), loss_of(euler, frames_right).item(), rel_tol=1e-9
    )
