"""The torch MANO layer: agreement with smplx, kinematics invariants, dtypes, gradients, errors."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from aria2mano.errors import InputError
from aria2mano.geometry.rotations import axis_angle_to_matrix
from aria2mano.hand.landmarks import OPENPOSE_FROM_MANO16_TIPS, TIP_VERTEX_IDS
from aria2mano.hand.layer import ManoLayer
from aria2mano.hand.model_file import ManoModel, load_mano, surrogate_path


def random_inputs(batch: int, dtype: torch.dtype, seed: int = 0) -> tuple[torch.Tensor, ...]:
    g = torch.Generator().manual_seed(seed)
    betas = torch.randn(batch, 10, generator=g, dtype=dtype)
    orient = torch.randn(batch, 3, generator=g, dtype=dtype)
    pose = 0.6 * torch.randn(batch, 45, generator=g, dtype=dtype)
    transl = 0.2 * torch.randn(batch, 3, generator=g, dtype=dtype)
    return betas, orient, pose, transl


@pytest.mark.parametrize("side", ["right", "left"])
def test_matches_smplx(side: str) -> None:
    smplx = pytest.importorskip("smplx")
    ref = smplx.MANO(
        str(surrogate_path(side)),
        is_rhand=side == "right",
        use_pca=False,
        flat_hand_mean=True,
        dtype=torch.float64,
    )
    ours = ManoLayer(load_mano(side), dtype=torch.float64)
    betas, orient, pose, transl = random_inputs(16, torch.float64, seed=7)
    with torch.no_grad():
        a = ref(betas=betas, global_orient=orient, hand_pose=pose, transl=transl)
        b = ours(betas, orient, pose, transl)
    assert (a.vertices - b.vertices).abs().max() < 1e-6
    assert (a.joints - b.joints).abs().max() < 1e-6
    tips = a.vertices[:, list(TIP_VERTEX_IDS)]
    expected = torch.cat([a.joints, tips], 1)[:, list(OPENPOSE_FROM_MANO16_TIPS)]
    assert (expected - b.landmarks).abs().max() < 1e-6


def test_matches_smplx_mean_pose(right: ManoModel) -> None:
    smplx = pytest.importorskip("smplx")
    ref = smplx.MANO(str(surrogate_path("right")), use_pca=False, flat_hand_mean=False, dtype=torch.float64)
    ours = ManoLayer(right, dtype=torch.float64, add_mean_pose=True)
    betas, orient, pose, transl = random_inputs(4, torch.float64, seed=2)
    with torch.no_grad():
        a = ref(betas=betas, global_orient=orient, hand_pose=pose, transl=transl)
        b = ours(betas, orient, pose, transl)
    assert (a.vertices - b.vertices).abs().max() < 1e-6


def test_zero_pose_is_template(layer64: ManoLayer, right: ManoModel) -> None:
    out = layer64()
    np.testing.assert_allclose(out.vertices[0].numpy(), right.v_template, atol=1e-12)
    np.testing.assert_allclose(out.joints[0].numpy(), right.J_regressor @ right.v_template, atol=1e-12)


def test_rigid_motion_equivariance(layer64: ManoLayer) -> None:
    """A global rotation about the wrist plus a translation moves every output rigidly."""
    betas, _, pose, _ = random_inputs(3, torch.float64, seed=1)
    base = layer64(betas, None, pose)
    rot = torch.tensor([[0.2, -1.1, 0.4]], dtype=torch.float64).expand(3, 3)
    t = torch.tensor([[0.1, -0.3, 0.05]], dtype=torch.float64).expand(3, 3)
    moved = layer64(betas, rot, pose, t)
    r = axis_angle_to_matrix(rot)
    wrist = base.joints[:, :1]
    expected = ((base.vertices - wrist) @ r.transpose(-1, -2)) + wrist + t[:, None]
    assert (moved.vertices - expected).abs().max() < 1e-12


def test_bone_lengths_are_pose_invariant(layer64: ManoLayer) -> None:
    betas, orient, pose, _ = random_inputs(5, torch.float64, seed=4)
    posed = layer64(betas, orient, pose).joints
    rest = layer64(betas).joints
    parents = layer64.parents.tolist()
    for j in range(1, 16):
        a = (posed[:, j] - posed[:, parents[j]]).norm(dim=-1)
        b = (rest[:, j] - rest[:, parents[j]]).norm(dim=-1)
        assert torch.allclose(a, b, atol=1e-12)


def test_matrix_and_axis_angle_inputs_agree(layer64: ManoLayer) -> None:
    betas, orient, pose, transl = random_inputs(4, torch.float64, seed=5)
    a = layer64(betas, orient, pose, transl)
    b = layer64(betas, axis_angle_to_matrix(orient), axis_angle_to_matrix(pose.reshape(4, 15, 3)), transl)
    assert torch.allclose(a.vertices, b.vertices, atol=1e-12)


def test_float32_close_to_float64(right: ManoModel, layer64: ManoLayer) -> None:
    layer32 = ManoLayer(right, dtype=torch.float32)
    inputs = random_inputs(8, torch.float64, seed=6)
    v64 = layer64(*inputs).vertices
    v32 = layer32(*(x.float() for x in inputs)).vertices
    assert v32.dtype == torch.float32
    assert (v32.double() - v64).abs().max() < 1e-5


def test_large_batch_matches_small(layer64: ManoLayer) -> None:
    """Skinning is chunked internally; a batch larger than a chunk gives the same answer."""
    inputs = random_inputs(300, torch.float64, seed=8)
    whole = layer64(*inputs).vertices
    part = layer64(*(x[250:] for x in inputs)).vertices
    assert torch.allclose(whole[250:], part, atol=1e-13)


def test_gradients(right: ManoModel) -> None:
    layer = ManoLayer(right, dtype=torch.float64)
    betas, orient, pose, transl = (x.requires_grad_() for x in random_inputs(2, torch.float64, seed=9))

    def f(b, o, p, t):
        return layer(b, o, p, t).landmarks

    assert torch.autograd.gradcheck(f, (betas, orient, pose, transl), eps=1e-6, atol=1e-5)


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"betas": torch.zeros(2, 9)}, "betas: shape"),
        ({"finger_pose": torch.zeros(2, 14, 3)}, "finger_pose: shape"),
        ({"global_orient": torch.zeros(2, 4)}, "global_orient: shape"),
        ({"finger_pose": torch.full((2, 15, 3), float("nan"))}, "finger_pose: contains NaN"),
        ({"betas": torch.zeros(3, 10), "finger_pose": torch.zeros(2, 15, 3)}, "batch size"),
        ({"transl": torch.zeros(2, 2)}, "transl: shape"),
    ],
)
def test_bad_inputs(right: ManoModel, kwargs: dict, match: str) -> None:
    layer = ManoLayer(right)
    full = {
        "betas": torch.zeros(2, 10),
        "global_orient": torch.zeros(2, 3),
        "finger_pose": torch.zeros(2, 15, 3),
        "transl": None,
    } | kwargs
    with pytest.raises(InputError, match=match):
        layer(**full)
