"""``hug export-grasps --format smplx`` against smplx itself: the exported parameters, fed to
``smplx.MANO`` with the MANO file the canonical hand was made from, pose the hand where the
grasps put it (joints and fingertip vertices = the grasps' landmarks)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

smplx = pytest.importorskip("smplx")
torch = pytest.importorskip("torch")

from aria2mano.hand.model_file import surrogate_path  # noqa: E402
from hug_grasp.hand.posing import HandPosing  # noqa: E402
from hug_grasp.io.canonical_hand import load_canonical_hand  # noqa: E402
from hug_grasp.io.grasps import Grasps, write_grasps  # noqa: E402
from hug_grasp.io.mano_params import read_mano_params  # noqa: E402

BIN = Path(sys.executable).parent


def cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(BIN / args[0]), *args[1:]], capture_output=True, text=True, timeout=120)


def random_grasps(hand, n: int, seed: int) -> Grasps:
    """``n`` grasps of ``hand`` in a camera frame: any wrist pose, fingers bent up to ~70°."""
    rng = np.random.default_rng(seed)
    wrist_rotation = Rotation.random(n, random_state=seed).as_matrix()
    fingers = Rotation.from_rotvec(0.7 * rng.standard_normal((n * 15, 3))).as_matrix().reshape(n, 15, 3, 3)
    wrist_position = rng.uniform(-0.3, 0.3, (n, 3)) + np.array([0, 0, 0.6])
    landmarks = HandPosing(hand)(wrist_position, wrist_rotation, fingers)
    return Grasps(
        wrist_position=wrist_position,
        wrist_rotation=wrist_rotation,
        finger_rotations=fingers,
        landmarks=landmarks,
        frame="camera",
        hand_checksum=hand.checksum,
        side=hand.side,
        T_world_camera=np.eye(4),
        object_id=np.array([f"obj{i}" for i in range(n)]),
    )


@pytest.mark.parametrize("side", ["right", "left"])
def test_smplx_poses_the_exported_grasps_where_hug_does(tmp_path: Path, side: str) -> None:
    beta = ",".join(["0.8", "-0.4", "0.3"] + ["0"] * 7)
    hand_file = tmp_path / "hand.npz"
    made = cli("aria2mano", "hand", "export", "--side", side, "--beta", beta, "-o", str(hand_file))
    assert made.returncode == 0, made.stderr
    hand = load_canonical_hand(tmp_path / "hand.npz")
    grasps = random_grasps(hand, 12, seed=3)
    write_grasps(tmp_path / "g.grasps.npz", grasps)

    out = cli(
        "hug", "export-grasps", str(tmp_path / "g.grasps.npz"), "--hand", str(tmp_path / "hand.npz"),
        "-o", str(tmp_path / "g.smplx.npz"),
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    params, header = read_mano_params(tmp_path / "g.smplx.npz")
    assert header["smplx"] == {"use_pca": False, "flat_hand_mean": True, "is_rhand": side == "right"}

    layer = smplx.MANO(str(surrogate_path(side)), dtype=torch.float64, **header["smplx"])
    with torch.no_grad():
        posed = layer(**{k: torch.from_numpy(v) for k, v in params.as_dict().items() if k != "betas"},
                      betas=torch.from_numpy(params.betas))  # fmt: skip
    joints, vertices = posed.joints.numpy(), posed.vertices.numpy()
    tips = vertices[:, np.asarray(hand["tip_vertex_ids"])]
    landmarks = np.concatenate([joints[:, :16], tips], 1)[:, np.asarray(hand["landmark_index"])]
    # within a micrometre (float32 storage gives ~3e-8 m)
    assert np.abs(joints[:, 0] - grasps.wrist_position).max() < 1e-6
    assert np.abs(landmarks - grasps.landmarks).max() < 1e-6
    # and hug's whole posed mesh (what the pictures and .glb files draw) is smplx's
    ours = HandPosing(hand).vertices(grasps.wrist_position, grasps.wrist_rotation, grasps.finger_rotations)
    assert np.abs(ours - vertices).max() < 1e-6
    assert np.array_equal(HandPosing(hand).faces, layer.faces.astype(np.int64))


def test_a_hand_that_is_not_the_grasps_is_refused(tmp_path: Path) -> None:
    for name, beta in (("a", "0.5"), ("b", "-0.5")):
        args = ("aria2mano", "hand", "export", "--side", "right", "--beta", beta + ",0,0,0,0,0,0,0,0,0")
        assert cli(*args, "-o", str(tmp_path / f"{name}.npz")).returncode == 0
    write_grasps(tmp_path / "g.grasps.npz", random_grasps(load_canonical_hand(tmp_path / "a.npz"), 2, seed=0))
    out = cli(
        "hug", "export-grasps", str(tmp_path / "g.grasps.npz"), "--hand", str(tmp_path / "b.npz"),
        "-o", str(tmp_path / "g.smplx.npz"),
    )  # fmt: skip
    assert out.returncode == 2, out.stderr
    assert "b.npz: checksum" in out.stderr, out.stderr
    assert out.stderr.count("\n") == 1, out.stderr
    assert not (tmp_path / "g.smplx.npz").exists()
