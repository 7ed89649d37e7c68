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
    done = cli("hug", "sim", "--bench", str(world / "bench"), "--robot-hand", hand, "-o", str(out))
    results = json.loads((out / "results.json").read_text())
    oracle = json.loads((world / "bench" / "bench.json").read_text())["oracle"]["grasps"]
    assert results["format"] == "hug.bench_results"
    assert results["robot"] == hand
    assert len(results["grasps"]) == oracle
    assert sum(results["stages"].values()) == oracle
    sr = results["aggregates"]["all"]["success_rate_pct"]
    assert sr["n"] == oracle
    assert 0 <= sr["mean"] <= 100
    assert done.stdout.startswith(f"{hand}: SR ")
    assert (out / "report.md").is_file()
    assert (out / f"{hand}.robot_grasps.npz").is_file()
    fingers = (out / "fingers.md").read_text()
    assert all(f"| {finger} |" in fingers for finger in ("thumb", "index", "middle", "ring", "pinky"))
    records = json.loads((out / "records.json").read_text())["grasps"]
    depths = [r["table_penetration_m"] for r in records]
    assert all(0 <= d < 0.2 for d in depths)
    inside = [r["object_penetration_m"] for r in records]
    assert all(0 <= d < 0.2 for d in inside)
    strict = sum(r["success"] and t <= 0.005 and d <= 0.01 for r, t, d in zip(records, depths, inside))
    # summary.json holds what fingers.md reports, counted from the records here
    summary = json.loads((out / "summary.json").read_text())
    assert summary["format"] == "hug.sim_summary"
    assert summary["grasps"] == oracle
    assert summary["held"] == sum(r["success"] for r in records)
    assert summary["table_deep"] == sum(d > 0.005 for d in depths)
    assert summary["object_deep"] == sum(d > 0.01 for d in inside)  # the protocol's max_penetration_m
    assert summary["strict_success_rate_pct"] == pytest.approx(100 * strict / oracle)
    assert "search" not in summary


def test_a_free_palm_reaches_the_fingertips_closer(world: Path, cli, tmp_path: Path) -> None:
    """--palm free lets the Ability hand move its palm, so its one-DoF fingers reach the human's
    fingertips more closely than from the fixed offset (the solver's own objective; whether
    more grasps hold is a measurement, in docs/results.md)."""
    import numpy as np

    tips = {}
    for palm in ("fixed", "free"):
        out = tmp_path / palm
        cli(
            "hug",
            "sim",
            "--bench",
            str(world / "bench"),
            "--robot-hand",
            "ability",
            "--palm",
            palm,
            "-o",
            str(out),
        )
        tips[palm] = np.load(out / "ability.robot_grasps.npz")["tip_error_m"].mean(1)
    assert np.median(tips["free"]) < 0.5 * np.median(tips["fixed"]), tips


def test_cleared_plans_stay_out_of_the_object_and_the_table(world: Path, cli, tmp_path: Path) -> None:
    """--clear: every planned pose that could be cleared ends within 10 mm of the object and
    5 mm of the table, so each grasp that holds is a strict success; fingers.md says so."""
    out = tmp_path / "cleared"
    cli("hug", "sim", "--bench", str(world / "bench"), "--robot-hand", "wuji", "--clear", "-o", str(out))
    doc = json.loads((out / "records.json").read_text())
    assert doc["cleared"] is True
    cleared = [r for r in doc["grasps"] if r["cleared_left_m"] == 0.0]
    assert len(cleared) >= 0.9 * len(doc["grasps"])
    assert all(r["object_penetration_m"] <= 0.01 and r["table_penetration_m"] <= 0.005 for r in cleared)
    assert all(0 <= r["cleared_opened"] <= 1 and r["cleared_back_m"] >= 0 for r in doc["grasps"])
    held = sum(r["success"] for r in doc["grasps"])
    strict = sum(r["success"] for r in cleared)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["strict_success_rate_pct"] == pytest.approx(100 * strict / len(doc["grasps"]))
    assert held - strict <= len(doc["grasps"]) - len(cleared)  # only the uncleared ones can fail it


def test_a_search_keeps_every_grasp_that_holds_and_only_adds(world: Path, cli, tmp_path: Path) -> None:
    """--search --clear: the first move is the grasp as it was, so a grasp that holds cleared
    holds searched, by move 0 and the same outcome; one kept by a later move holds within the
    strict limits, after that many tries; one that none holds is reported as it was (-1, after
    all of them); the strict SR can only rise."""
    from hug_grasp.execution.moves import MOVES

    runs = {}
    for flags in (("--clear",), ("--clear", "--search", "12")):
        out = tmp_path / "-".join(flags)
        cli("hug", "sim", "--bench", str(world / "bench"), "--robot-hand", "wuji", *flags, "-o", str(out))
        runs[flags] = json.loads((out / "records.json").read_text())
    cleared, searched = runs[("--clear",)], runs[("--clear", "--search", "12")]
    assert searched["searched"] == 12 < len(MOVES)
    assert cleared["searched"] == 0

    def strict(r: dict) -> bool:
        return r["success"] and r["object_penetration_m"] <= 0.01 and r["table_penetration_m"] <= 0.005

    for before, after in zip(cleared["grasps"], searched["grasps"], strict=True):
        unmoved = {key: value for key, value in after.items() if not key.startswith("search_")}
        if before["success"] and before["cleared_left_m"] == 0.0:
            assert after["search_move"] == 0
            assert after["search_tried"] == 1
        if after["search_move"] in (0, -1):
            assert unmoved == before
        if after["search_move"] >= 0:
            assert strict(after)
            assert after["search_tried"] == after["search_move"] + 1
        else:
            assert after["search_tried"] == 12
    assert sum(map(strict, searched["grasps"])) >= sum(map(strict, cleared["grasps"]))
    moves = [r["search_move"] for r in searched["grasps"]]
    later = sum(m > 0 for m in moves)
    summary = json.loads((tmp_path / "--clear---search-12" / "summary.json").read_text())
    assert summary["search"] == {
        "held_as_retargeted": moves.count(0),
        "held_by_a_later_move": later,
        "held_by_none": moves.count(-1),
    }
