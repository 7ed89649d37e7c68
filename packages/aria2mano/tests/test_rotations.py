"""Rotation conversions: round trips, edge cases near 0 and pi, float32 and float64."""

from __future__ import annotations

import math

import pytest
import torch

from aria2mano.geometry.rotations import (
    axis_angle_to_matrix,
    euler_xyz_from_matrix,
    matrix_from_euler_xyz,
    matrix_to_6d,
    matrix_to_axis_angle,
    rotation_6d_to_matrix,
)


def random_axis_angles(n: int, dtype: torch.dtype, max_angle: float = math.pi - 1e-3) -> torch.Tensor:
    g = torch.Generator().manual_seed(0)
    axis = torch.nn.functional.normalize(torch.randn(n, 3, generator=g, dtype=dtype), dim=-1)
    angle = torch.rand(n, 1, generator=g, dtype=dtype) * max_angle
    return axis * angle


def test_axis_angle_matrix_round_trip_float64() -> None:
    aa = random_axis_angles(2000, torch.float64)
    edge = torch.tensor(
        [[0.0, 0.0, 0.0], [1e-9, 0, 0], [0, math.pi - 1e-7, 0], [0.5, 0.5, 0.5]], dtype=torch.float64
    )
    aa = torch.cat([aa, edge])
    back = matrix_to_axis_angle(axis_angle_to_matrix(aa))
    assert torch.allclose(axis_angle_to_matrix(back), axis_angle_to_matrix(aa), atol=1e-10)
    inner = aa.norm(dim=-1) < math.pi - 1e-3
    assert (back[inner] - aa[inner]).abs().max() < 1e-6


def test_matrix_is_a_rotation() -> None:
    r = axis_angle_to_matrix(random_axis_angles(500, torch.float64))
    eye = torch.eye(3, dtype=torch.float64)
    assert torch.allclose(r @ r.transpose(-1, -2), eye.expand_as(r), atol=1e-12)
    assert torch.allclose(torch.linalg.det(r), torch.ones(500, dtype=torch.float64), atol=1e-12)


def test_rodrigues_known_answer() -> None:
    r = axis_angle_to_matrix(torch.tensor([0.0, 0.0, math.pi / 2], dtype=torch.float64))
    expected = torch.tensor([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]], dtype=torch.float64)
    assert torch.allclose(r, expected, atol=1e-15)


@pytest.mark.parametrize("dtype,tol", [(torch.float64, 1e-12), (torch.float32, 1e-6)])
def test_6d_round_trip(dtype: torch.dtype, tol: float) -> None:
    r = axis_angle_to_matrix(random_axis_angles(1000, dtype))
    d6 = matrix_to_6d(r)
    assert d6.shape == (1000, 6)
    assert (rotation_6d_to_matrix(d6) - r).abs().max() < tol
    # The decoder projects any 6-vector onto a rotation; re-encoding it is stable.
    noisy = d6 + 0.1 * torch.randn_like(d6)
    r2 = rotation_6d_to_matrix(noisy)
    assert (rotation_6d_to_matrix(matrix_to_6d(r2)) - r2).abs().max() < tol * 10


def test_6d_uses_columns() -> None:
    r = axis_angle_to_matrix(torch.tensor([0.3, -0.2, 0.9], dtype=torch.float64))
    d6 = matrix_to_6d(r)
    assert torch.equal(d6[:3], r[:, 0])
    assert torch.equal(d6[3:], r[:, 1])


def test_6d_axis_angle_chain_round_trip() -> None:
    aa = random_axis_angles(1000, torch.float64)
    back = matrix_to_axis_angle(rotation_6d_to_matrix(matrix_to_6d(axis_angle_to_matrix(aa))))
    assert (back - aa).abs().max() < 1e-6


def test_euler_xyz_round_trip() -> None:
    g = torch.Generator().manual_seed(3)
    e = (torch.rand(500, 3, generator=g, dtype=torch.float64) - 0.5) * torch.tensor(
        [6.0, 3.0, 6.0], dtype=torch.float64
    )
    assert (euler_xyz_from_matrix(matrix_from_euler_xyz(e)) - e).abs().max() < 1e-9


def test_gradients_are_finite_at_identity() -> None:
    aa = torch.zeros(4, 3, dtype=torch.float64, requires_grad=True)
    axis_angle_to_matrix(aa).sum().backward()
    assert torch.isfinite(aa.grad).all()
