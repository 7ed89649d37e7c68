"""Rotations, normalisation and the flow-matching loss: known answers and invariants."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from hug_grasp.data.normalise import Normaliser
from hug_grasp.geometry.rotations import matrix_to_6d, rotation_6d_to_matrix
from hug_grasp.hand.kinematics import HandKinematics
from hug_grasp.io.canonical_hand import load_canonical_hand
from hug_grasp.training.loss import flow_matching_loss, interpolate, state_landmarks


def random_rotations(n: int, generator: torch.Generator) -> torch.Tensor:
    q = torch.linalg.qr(torch.randn(n, 3, 3, generator=generator, dtype=torch.float64))[0]
    return q * torch.sign(torch.linalg.det(q))[:, None, None]


@pytest.fixture
def kin(tmp_path: Path, write_hand) -> HandKinematics:
    write_hand(tmp_path / "hand.npz", kinematic=True)
    return HandKinematics(load_canonical_hand(tmp_path / "hand.npz"), dtype=torch.float64)


def test_6d_round_trip() -> None:
    g = torch.Generator().manual_seed(0)
    R = random_rotations(100, g)
    assert torch.allclose(rotation_6d_to_matrix(matrix_to_6d(R)), R, atol=1e-12)
    d6 = torch.randn(100, 6, generator=g, dtype=torch.float64)  # any 6 numbers decode to a rotation
    M = rotation_6d_to_matrix(d6)
    assert torch.allclose(
        M @ M.transpose(1, 2), torch.eye(3, dtype=torch.float64).expand(100, 3, 3), atol=1e-12
    )
    assert torch.allclose(torch.linalg.det(M), torch.ones(100, dtype=torch.float64))


def test_kinematics_at_rest_and_rigid_motion(kin: HandKinematics) -> None:
    g = torch.Generator().manual_seed(1)
    eye = torch.eye(3, dtype=torch.float64)
    wrist = kin.rest_joints[0][None]
    rest = kin(wrist, eye[None], eye.expand(1, 15, 3, 3))
    joints = kin.rest_joints[kin.landmark_index[kin.landmark_index < 16]]
    assert torch.allclose(rest[0, kin.landmark_index < 16], joints)
    # Moving the wrist rigidly moves every landmark rigidly.
    fingers = random_rotations(15, g)[None]
    R, t = random_rotations(1, g), torch.randn(1, 3, generator=g, dtype=torch.float64)
    base = kin(wrist, eye[None], fingers)
    moved = kin(t, R, fingers)
    expected = (base - wrist[:, None]) @ R[0].T + t[:, None]
    assert torch.allclose(moved, expected, atol=1e-10)


def test_normaliser_round_trip() -> None:
    g = torch.Generator().manual_seed(2)
    samples = [{"target": torch.randn(99, generator=g) * 3 + 1} for _ in range(50)]
    norm = Normaliser.fit(samples)
    x = torch.stack([s["target"] for s in samples])
    z = norm.normalise(x)
    assert torch.allclose(z.mean(0), torch.zeros(99), atol=1e-5)
    assert torch.allclose(norm.denormalise(z), x, atol=1e-5)
    again = Normaliser.from_state_dict(norm.state_dict())
    assert torch.equal(again.mean, norm.mean)
    assert torch.equal(again.std, norm.std)


def test_flow_loss_is_zero_for_the_true_velocity_and_positive_otherwise(kin: HandKinematics) -> None:
    g = torch.Generator().manual_seed(3)
    b = 8
    wrist = torch.randn(b, 3, generator=g, dtype=torch.float64) * 0.05
    fingers = matrix_to_6d(random_rotations(b * 15, g)).reshape(b, 90)
    state = torch.cat([wrist, matrix_to_6d(random_rotations(b, g)), fingers], 1)
    norm = Normaliser(torch.zeros(99), torch.ones(99))
    noise = torch.randn(b, 99, generator=g, dtype=torch.float64)
    t = torch.rand(b, generator=g, dtype=torch.float64)
    exact = flow_matching_loss(noise - state, state, noise, t, kin, normaliser=norm)
    assert exact.total.item() < 1e-12
    assert exact.landmarks.item() < 1e-9
    # x̂₀ of the true velocity is the data point itself.
    assert torch.allclose(interpolate(state, noise, t) - t[:, None] * (noise - state), state)
    wrong = (noise - state + 0.1 * torch.randn(b, 99, generator=g, dtype=torch.float64)).requires_grad_(True)
    parts = flow_matching_loss(wrong, state, noise, t, kin, normaliser=norm)
    parts.total.backward()
    assert parts.velocity.item() > 0
    assert parts.landmarks.item() > 0
    assert wrong.grad.abs().sum() > 0
    # Near noise (t = 1) the landmark term switches off; near data (t = 0) it counts fully.
    ones = flow_matching_loss(
        wrong.detach(), state, noise, torch.ones(b, dtype=torch.float64), kin, normaliser=norm
    )
    assert torch.isclose(ones.total, ones.velocity)
    without = flow_matching_loss(wrong.detach(), state, noise, t, None, normaliser=norm)
    assert torch.isclose(without.total, without.velocity)
    assert state_landmarks(state, kin).shape == (b, 21, 3)


@pytest.mark.parametrize(("group", "uniform", "groups"), [(0, 3 / 99, 1 / 3), (2, 90 / 99, 1 / 3)])
def test_the_velocity_weighting_known_answers(group: int, uniform: float, groups: float) -> None:
    """A unit velocity error on one group of the state (0: wrist translation, 3 numbers; 2: the
    fingers, 90): the uniform MSE counts its share of the 99 numbers, the group weighting a
    third whatever its size."""
    x0, noise, t = torch.zeros(4, 99), torch.zeros(4, 99), torch.full((4,), 0.5)
    v = torch.zeros(4, 99)
    start = (0, 3, 9)[group]
    v[:, start : start + (3, 6, 90)[group]] = 1.0
    normaliser = Normaliser(torch.zeros(99), torch.ones(99))
    for weighting, expected in (("uniform", uniform), ("groups", groups)):
        parts = flow_matching_loss(v, x0, noise, t, None, normaliser=normaliser, weighting=weighting)
        assert parts.velocity.item() == pytest.approx(expected)
