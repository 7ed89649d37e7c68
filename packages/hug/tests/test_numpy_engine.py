"""The NumPy engine computes what the torch model computes, and never imports torch.

Every check runs both on the same inputs and the same noise: the scene tokens, the velocity and
the sampled states of the configs the engine runs (the small model and its ablations, with
non-trivial random weights and BatchNorm statistics), the shipped model on the shipped frame,
and the NumPy twins of the grasp-state decoding and the hand's posing.
"""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch
from click.testing import CliRunner

from hug_grasp.cli import main
from hug_grasp.data.grasp_state import decode
from hug_grasp.data.samples import to_model_frame
from hug_grasp.errors import InputError
from hug_grasp.hand.kinematics import HandKinematics, decode_state
from hug_grasp.hand.posing import HandPosing
from hug_grasp.io.canonical_hand import load_canonical_hand
from hug_grasp.io.rgbd_frame import model_view, read_rgbd_frame
from hug_grasp.model.hug_model import HugModel
from hug_grasp.model.numpy_forward import NumpyHugModel, scene_encoder
from hug_grasp.prediction.frame import view_inputs
from hug_grasp.prediction.loading import load_predictor, open_checkpoint
from hug_grasp.prediction.numpy_predictor import NumpyPredictor
from hug_grasp.prediction.predictor import Predictor

FRAME = Path(__file__).resolve().parents[3] / "examples" / "frame.npz"


def close(a: np.ndarray, b: np.ndarray, relative: float = 1e-5) -> bool:
    return a.shape == b.shape and float(np.abs(a - b).max()) <= relative * float(np.abs(b).max())


ABLATIONS = {
    "small": {},
    "no_painting": {"painting": False},
    "points_only": {"use_image": False, "point_colours": False},
    "rgb_only": {"use_points": False},
    "gravity": {"frame": "gravity"},  # painting projects the model-frame centroids turned back
    "fusion_norm": {"fusion_norm": True, "use_points": False},
    # the local shape code on the RGB-only tokens, and beside the point tokens in the gravity frame
    "shape_code": {"shape_points": 64, "use_points": False, "fusion_norm": True},
    "shape_code_points": {"shape_points": 32, "frame": "gravity"},
    "shape_only": {"shape_points": 64, "use_points": False, "use_image": False, "fusion_norm": True},
    # the percentile code: torch.quantile against np.percentile, in the gravity frame
    "shape_percentiles": {
        "shape_points": 64,
        "shape_code": "percentiles",
        "use_points": False,
        "use_image": False,
        "frame": "gravity",
    },
}


@pytest.mark.parametrize("ablation", sorted(ABLATIONS))
def test_engines_agree_on_the_configs_numpy_runs(
    tiny_config, random_model, scene_inputs, torch_run, ablation: str
) -> None:
    cfg = replace(tiny_config(), num_points=512, **ABLATIONS[ablation])
    model = random_model(cfg)
    inputs = scene_inputs(cfg.num_points)
    if cfg.frame == "gravity":
        inputs = to_model_frame(inputs, np.array([0.0, -0.8, -0.6]), "gravity")
    noise = np.random.default_rng(1).standard_normal((5, 99)).astype(np.float32)
    scene_t, states_t = torch_run(model, inputs, noise, steps=4)
    engine = NumpyHugModel(cfg, {k: v.numpy() for k, v in model.state_dict().items()})
    scene_n = scene_encoder(engine.w, cfg, inputs)
    # not trivial
    assert np.abs(scene_t).max() > 0.5
    assert np.abs(states_t - noise).max() > 0.1
    # float32 both ways: within 1e-5 of the largest value (random weights make values of ~100)
    assert close(scene_n, scene_t)
    assert close(engine.sample(inputs, noise, steps=4), states_t)


def test_the_shipped_model_gives_the_same_grasps_on_both_engines(torch_run) -> None:
    ckpt, hand = open_checkpoint(None)
    on_torch = Predictor.from_checkpoint(ckpt, hand, precision="fp32")
    on_numpy = NumpyPredictor.from_checkpoint(ckpt, hand)
    inputs = view_inputs(model_view(read_rgbd_frame(FRAME), (112, 98)), on_numpy.sample_params, 0)
    noise = np.random.default_rng(0).standard_normal((16, 99)).astype(np.float32)
    _, states_t = torch_run(on_torch.model, inputs, noise, steps=50)
    assert np.allclose(on_numpy.model.sample(inputs, noise, 50), states_t, atol=1e-4)
    # The rest of the path: denormalised, decoded and posed alike.
    state = states_t * ckpt.state_std + ckpt.state_mean
    rot_t = decode_state(torch.from_numpy(state).double())
    rot_n = decode(state.astype(np.float64))
    assert all(np.allclose(a.numpy(), b, atol=1e-9) for a, b in zip(rot_t, rot_n, strict=True))
    wrist = rot_n[0] + inputs["query"]
    kin = HandKinematics(hand, dtype=torch.float64)
    posed_t = kin(torch.from_numpy(wrist), torch.from_numpy(rot_n[1]), torch.from_numpy(rot_n[2])).numpy()
    assert np.allclose(HandPosing(hand)(wrist, rot_n[1], rot_n[2]), posed_t, atol=1e-9)


class Arrays:
    """A canonical hand's arrays with pose blend shapes added (the posing reads only these)."""

    def __init__(self, arrays: dict) -> None:
        self.arrays = arrays

    def __getitem__(self, name: str) -> np.ndarray:
        return self.arrays[name]


@pytest.mark.parametrize("blend_shapes", [False, True])
def test_posing_matches_the_torch_kinematics(tmp_path: Path, write_hand, blend_shapes: bool) -> None:
    write_hand(tmp_path / "hand.npz", kinematic=True)
    hand = load_canonical_hand(tmp_path / "hand.npz")
    rng = np.random.default_rng(4)
    if blend_shapes:
        hand = Arrays({**hand.arrays, "posedirs": rng.normal(scale=0.01, size=(778, 3, 135))})
    wrist, rot, fingers = decode(rng.normal(size=(6, 99)))
    expected = HandKinematics(hand, dtype=torch.float64)(
        *(torch.from_numpy(a) for a in (wrist, rot, fingers))
    )
    assert np.allclose(HandPosing(hand)(wrist, rot, fingers), expected.numpy(), atol=1e-10)


def test_weights_of_another_config_are_refused(tiny_config, scene_inputs) -> None:
    cfg = tiny_config()
    arrays = {k: v.numpy() for k, v in HugModel(cfg).state_dict().items()}
    inputs = scene_inputs(cfg.num_points)
    noise = np.zeros((1, 99), np.float32)
    with pytest.raises(InputError, match="weights do not match the config \\(missing"):
        NumpyHugModel(replace(cfg, fusion_layers=2), arrays).sample(inputs, noise, 1)
    with pytest.raises(InputError, match="weights do not match the config \\(1 unexpected"):
        NumpyHugModel(cfg, {**arrays, "scene.extra.weight": np.zeros(3, np.float32)}).sample(inputs, noise, 1)


def test_engine_choice_and_refusals() -> None:
    assert type(load_predictor(None)).__name__ == "NumpyPredictor"  # auto: the CPU-sized model on the CPU
    assert type(load_predictor(None, engine="torch")).__name__ == "Predictor"
    assert type(load_predictor(None, precision="bf16")).__name__ == "Predictor"
    with pytest.raises(InputError, match=r"^engine numpy: runs CPU-sized configs"):
        load_predictor(None, device="cuda", engine="numpy")
    argv = ["predict", "--rgbd", str(FRAME), "--click", "112,98", "--engine", "numpy", "--device", "cuda"]
    result = CliRunner().invoke(main, argv)
    assert result.exit_code == 2
    assert result.output.startswith("error: --engine numpy:")
    assert len(result.output.strip().splitlines()) == 1


def test_the_headline_command_never_imports_torch(tmp_path: Path) -> None:
    argv = ["predict", "--rgbd", str(FRAME), "--click", "112,98", "-o", str(tmp_path / "out")]
    script = (
        "import sys; from hug_grasp.cli import main\n"
        f"try: main({argv!r})\n"
        "except SystemExit as e: assert e.code in (0, None), e.code\n"
        "print('torch' in sys.modules)\n"
    )
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().splitlines()[-1] == "False"
    summary = json.loads((tmp_path / "out" / "prediction.json").read_text())
    assert len(summary["grasps"]) == 16


def test_the_numpy_and_torch_6d_rotations_agree() -> None:
    """data/grasp_state's NumPy 6D helpers against geometry/rotations' torch ones."""
    from hug_grasp.data.grasp_state import matrix_to_6d_np, rotation_6d_to_matrix_np
    from hug_grasp.geometry.rotations import matrix_to_6d, rotation_6d_to_matrix

    d6 = np.random.default_rng(0).standard_normal((64, 6))
    R = rotation_6d_to_matrix_np(d6)
    np.testing.assert_allclose(R, rotation_6d_to_matrix(torch.from_numpy(d6)).numpy(), atol=1e-12)
    np.testing.assert_allclose(R @ np.swapaxes(R, -1, -2), np.broadcast_to(np.eye(3), R.shape), atol=1e-12)
    np.testing.assert_array_equal(matrix_to_6d_np(R), matrix_to_6d(torch.from_numpy(R)).numpy())
