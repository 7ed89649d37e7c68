"""examples/value_chain/samples_sweep.py reads a `hug bench --keep K --verify` folder's two
orders of the same samples right: known answers on a folder written here."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np

from hug_grasp.io.grasps import Grasps, write_grasps

ROOT = Path(__file__).resolve().parents[1]
spec = importlib.util.spec_from_file_location("samples_sweep", ROOT / "examples/value_chain/samples_sweep.py")
sweep_module = importlib.util.module_from_spec(spec)
spec.loader.exec_module(sweep_module)


def _grasps(positions: np.ndarray, scores: np.ndarray, names: list[str], view: str) -> Grasps:
    n = len(positions)
    return Grasps(
        wrist_position=positions,
        wrist_rotation=np.tile(np.eye(3), (n, 1, 1)),
        finger_rotations=np.tile(np.eye(3), (n, 15, 1, 1)),
        landmarks=np.zeros((n, 21, 3)),
        frame="world",
        object_id=np.array(names),
        view_id=np.array([view] * n),
        score=scores,
    )


def _results(path: Path, success: list[bool], depth_m: list[float | None] | None = None) -> None:
    path.mkdir(parents=True, exist_ok=True)
    depth_m = depth_m or [None] * len(success)
    grasps = [
        {"grasp": i, "success": s, "penetration_depth_m": d}
        for i, (s, d) in enumerate(zip(success, depth_m, strict=True))
    ]
    (path / "results.json").write_text(json.dumps({"grasps": grasps}))


def test_the_policies_on_a_known_folder(tmp_path: Path) -> None:
    """Two pairs of K = 4. Rank order is by score (high first). Pair a: the estimate lifts rank
    1 and 3, rank 1 from deeper inside it; the true object holds rank 3 only. Pair b got no
    estimate, and holds at rank 2."""
    K = 4
    rank_a = np.array([[0.0, 0, 0], [0.1, 0, 0], [0.2, 0, 0], [0.3, 0, 0]])
    rank_b = rank_a + np.array([0, 1.0, 0])
    scores = np.array([-0.01, -0.02, -0.03, -0.04])
    # predicted.grasps.npz: pair a in verified order (ranks 3, 1, 0, 2), pair b in rank order.
    order_a = [3, 1, 0, 2]
    main = _grasps(
        np.concatenate([rank_a[order_a], rank_b]),
        np.concatenate([scores[order_a], scores]),
        ["a"] * K + ["b"] * K,
        "v0",
    )
    write_grasps(tmp_path / "predicted.grasps.npz", main)
    true_rank_a, true_rank_b = [False, False, False, True], [False, False, True, False]
    _results(tmp_path, [true_rank_a[r] for r in order_a] + true_rank_b)
    verify = tmp_path / "verify"
    verify.mkdir()
    write_grasps(verify / "samples.grasps.npz", _grasps(rank_a, scores, ["d0_v0000_a"] * K, "v0"))
    _results(verify / "results", [False, True, False, True], [0.02, 0.009, None, 0.004])

    pairs = sweep_module.pairs(tmp_path)
    assert [list(t) for t, _ in pairs] == [true_rank_a, true_rank_b]
    lifts, depth_m = pairs[0][1]
    assert list(lifts) == [False, True, False, True]
    assert list(depth_m) == [0.02, 0.009, 0.0, 0.004]
    assert pairs[1][1] is None

    table = sweep_module.sweep(tmp_path, [K], subsets=1)["sr_pct"][K]
    assert table["ranked"]["mean"] == 0.0  # rank 0 holds in neither pair
    assert table["verified"]["mean"] == 50.0  # pair a: rank 3, the shallower lifter, holds
    assert table["any"]["mean"] == 100.0
    # With k = 1 every policy is the one sample drawn: the mean of all samples.
    one = sweep_module.sweep(tmp_path, [1], subsets=200)["sr_pct"][1]
    assert abs(one["verified"]["mean"] - one["ranked"]["mean"]) < 1e-9
    assert abs(one["ranked"]["mean"] - 25.0) < 8.0
