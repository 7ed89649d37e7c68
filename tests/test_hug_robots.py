"""hug sim on the synthetic world's benchmark: its oracle MANO grasps retargeted to the Ability
and WUJI hands and executed in MuJoCo, results in aria2mesh's layout. Slow: builds on the
session's world."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("hand", ["ability", "wuji"])
def test_sim_reports_a_success_rate_per_hand(world: Path, cli, tmp_path: Path, hand: str) -> None:
    out = tmp_path / hand
    done = cli("hug", "sim", "--bench", str(world / "bench"), "--hand", hand, "-o", str(out))
    results = json.loads((out / "results.json").read_text())
    oracle = json.loads((world / "bench" / "bench.json").read_text())["oracle"]["grasps"]
    assert results["format"] == "hug.bench_results" and results["robot"] == hand
    assert len(results["grasps"]) == oracle and sum(results["stages"].values()) == oracle
    sr = results["aggregates"]["all"]["success_rate_pct"]
    assert sr["n"] == oracle and 0 <= sr["mean"] <= 100
    assert done.stdout.startswith(f"{hand}: SR ") and (out / "report.md").is_file()
    assert (out / f"{hand}.robot_grasps.npz").is_file()
