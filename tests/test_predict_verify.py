"""``hug predict --verify``: the frame's samples run by aria2mesh on the clicked object as the
frame sees it, those that lift it first (the shallowest first), and prediction.json saying which
lifted; without aria2mesh, one line naming the extra and nothing written."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from hug_grasp.io.grasps import read_grasps

ROOT = Path(__file__).resolve().parents[1]
FRAME = ROOT / "examples" / "frame.npz"


def test_predict_verify_orders_by_what_lifts_the_estimate(tmp_path: Path, cli) -> None:
    cli("aria2mano", "hand", "export", "-o", str(tmp_path / "hand.npz"))
    out = tmp_path / "pred"
    done = cli("hug", "predict", "--rgbd", str(FRAME), "--click", "112,98", "--method", "heuristic",
               "--mano", str(tmp_path / "hand.npz"), "-k", "8", "--verify", "-o", str(out))  # fmt: skip
    doc = json.loads((out / "prediction.json").read_text())
    v = doc["verify"]
    # aria2mesh's own records of the samples, in their ranked order, against what hug says.
    tried = json.loads((out / "verify" / "results" / "results.json").read_text())["grasps"]
    holds = np.zeros(8, bool)
    depth = np.zeros(8)
    for r in tried:
        holds[r["grasp"]], depth[r["grasp"]] = r["success"], r["penetration_depth_m"] or 0.0
    order = np.array(v["sampled_index"])
    assert sorted(order) == list(range(8))
    assert v["lifted"] == int(holds.sum())
    assert v["lifts"] == holds[order].tolist()
    assert np.allclose(v["depth_in_estimate_m"], depth[order], atol=1e-5)
    lifters = order[: v["lifted"]]
    # the shallowest first
    assert holds[lifters].all()
    assert (np.diff(depth[lifters]) >= 0).all()
    assert (np.diff(order[v["lifted"] :]) > 0).all()  # the rest keep their rank order
    # The grasps file holds the samples in that order (the simulated ones are world frame).
    samples = read_grasps(out / "verify" / "samples.grasps.npz")
    written = read_grasps(out / "grasps.grasps.npz").to_world()
    assert np.allclose(written.wrist_position, samples.wrist_position[order], atol=1e-6)
    scores = np.array([g["score"] for g in doc["grasps"]])
    assert (np.diff(scores[v["lifted"] :]) <= 0).all()  # the rest best-ranked first
    assert f"{v['lifted']} of 8 lift the observed object" in done.stdout
    assert doc["timing_s"]["verify"] > 0
    assert (out / "verify" / "sim_hand" / "hand.json").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["hand.npz", "pred"]  # nothing outside OUT


def test_predict_verify_without_aria2mesh_fails_in_one_line(tmp_path: Path, cli) -> None:
    cli("aria2mano", "hand", "export", "-o", str(tmp_path / "hand.npz"))
    args = [sys.executable, "-m", "hug_grasp", "predict", "--rgbd", str(FRAME), "--click", "112,98",
            "--method", "heuristic", "--mano", str(tmp_path / "hand.npz"), "--verify"]  # fmt: skip
    # No aria2mesh on PATH (only the system's folders), then a $HUG_ARIA2MESH that is no program.
    missing = {"MUJOCO_GL": "egl", "PATH": "/usr/bin:/bin"}
    wrong = {**missing, "HUG_ARIA2MESH": str(tmp_path / "hand.npz")}
    for env, expected in ((missing, "pip install 'hug-grasp[bench]'"), (wrong, "$HUG_ARIA2MESH=")):
        out = tmp_path / "out"
        done = subprocess.run([*args, "-o", str(out)], capture_output=True, text=True, env=env, timeout=120)
        lines = done.stderr.strip().splitlines()
        assert done.returncode == 2, done.stderr
        assert len(lines) == 1, done.stderr
        assert expected in lines[0], done.stderr
        assert not out.exists()
