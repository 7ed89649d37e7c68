"""The model that ships: the README's headline command on the shipped frame, with no flag but
``--rgbd`` and ``--click`` (no --checkpoint, no $HUG_CHECKPOINT)."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from hug_grasp.cli import main
from hug_grasp.data.samples import back_project
from hug_grasp.io.checkpoint import load_checkpoint
from hug_grasp.io.grasps import read_grasps
from hug_grasp.io.rgbd_frame import read_rgbd_frame
from hug_grasp.weights import shipped_checkpoint

FRAME = Path(__file__).resolve().parents[3] / "examples" / "frame.npz"
MAX_MB = 20  # the size the model may take in the wheel


def _clicked_object_points(u: int, v: int) -> np.ndarray:
    """(N, 3) camera-frame points of the shipped frame's object under pixel (u, v)."""
    frame = read_rgbd_frame(FRAME)
    xyz, index = back_project(frame.depth, frame.K)
    return xyz.T[frame.labels.reshape(-1)[index] == frame.labels[v, u]]


def test_the_shipped_checkpoint_is_a_small_checkpoint_for_its_own_hand() -> None:
    folder = shipped_checkpoint()
    assert folder is not None, "hug_grasp/weights/hug_small/ is missing: the build ships no model"
    assert (folder / "model.safetensors").stat().st_size <= MAX_MB * 1e6
    assert (folder.parent / "MODEL_CARD.md").is_file()
    ckpt = load_checkpoint(folder)  # the same safetensors path and checks as any checkpoint
    assert ckpt.config.image_encoder != "dinov2"  # runs without downloaded backbone weights


def test_headline_command_predicts_valid_grasps_near_the_click(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.delenv("HUG_CHECKPOINT", raising=False)
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["predict", "--rgbd", str(FRAME), "--click", "112,98", "-o", str(out)])
    assert result.exit_code == 0, result.output
    grasps = read_grasps(out / "grasps.grasps.npz")
    summary = json.loads((out / "prediction.json").read_text())
    folder = shipped_checkpoint()
    assert summary["checkpoint"] == str(folder)
    assert summary["checkpoint_origin"] == "shipped"
    stored = json.loads((folder / "config.json").read_text())["files"]["model.safetensors"]
    assert (
        summary["checkpoint_weights_sha256"]
        == stored
        == hashlib.sha256((folder / "model.safetensors").read_bytes()).hexdigest()
    )
    query = np.asarray(summary["query_point_m"])
    assert len(grasps) == 16  # the default K
    # Valid: finite, proper rotations, a hand of plausible size.
    assert np.isfinite(grasps.landmarks).all()
    assert np.isfinite(grasps.wrist_position).all()
    R = grasps.wrist_rotation
    assert np.allclose(R @ R.transpose(0, 2, 1), np.eye(3), atol=1e-4)
    assert np.allclose(np.linalg.det(R), 1.0, atol=1e-4)
    span = np.linalg.norm(grasps.landmarks[:, 12] - grasps.landmarks[:, 0], axis=1)  # wrist to middle tip
    assert ((span > 0.10) & (span < 0.25)).all()
    # Near the click (a 20 cm ball): every grasp's wrist within 25 cm of the clicked point, half
    # of the grasps with a fingertip within 6 cm of it, and every grasp on the clicked object:
    # its nearest fingertip within a finger's length (8 cm) of the object's observed surface
    # (the frame's label under the click, back-projected; its visible surface spans 20 cm).
    wrist = np.linalg.norm(grasps.wrist_position - query, axis=1)
    tips = grasps.landmarks[:, [4, 8, 12, 16, 20]]
    nearest_tip = np.linalg.norm(tips - query, axis=-1).min(axis=1)
    assert wrist.max() < 0.25, (wrist, nearest_tip)
    assert np.median(nearest_tip) < 0.06, (wrist, nearest_tip)
    tip_to_object = np.linalg.norm(tips[:, :, None] - _clicked_object_points(112, 98), axis=-1).min(
        axis=(1, 2)
    )
    assert tip_to_object.max() < 0.08, tip_to_object
    for picture in ("overlay.png", "view3d.png"):
        assert (out / picture).stat().st_size > 1000


def test_without_a_pose_the_support_gives_the_shipped_model_its_up(tmp_path: Path, monkeypatch) -> None:
    """The shipped model works in the view's gravity frame: a frame without ``T_world_camera``
    takes up from the support plane under the click, and its grasps still reach the object."""
    monkeypatch.delenv("HUG_CHECKPOINT", raising=False)
    with np.load(FRAME) as z:
        arrays = {k: z[k] for k in z.files if k != "T_world_camera"}
    posed_off = tmp_path / "no_pose.npz"
    np.savez(posed_off, **arrays)
    out = tmp_path / "out"
    args = ["predict", "--rgbd", str(posed_off), "--click", "112,98", "-o", str(out)]
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 0, result.output
    tips = read_grasps(out / "grasps.grasps.npz").landmarks[:, [4, 8, 12, 16, 20]]
    tip_to_object = np.linalg.norm(tips[:, :, None] - _clicked_object_points(112, 98), axis=-1).min(
        axis=(1, 2)
    )
    assert tip_to_object.max() < 0.08, tip_to_object


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--method", "nope"], "--method"),
        (["--click", "0,0"], "click"),
    ],
)
def test_headline_command_refuses_bad_input_in_one_line(tmp_path: Path, args: list, message: str) -> None:
    base = {"--rgbd": str(FRAME), "--click": "112,98", "-o": str(tmp_path / "o")}
    for k in range(0, len(args), 2):
        base[args[k]] = args[k + 1]
    result = CliRunner().invoke(main, ["predict", *[x for kv in base.items() for x in kv]])
    assert result.exit_code == 2
    assert message in result.output
    assert "Traceback" not in result.output
