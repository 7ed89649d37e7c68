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
    deep = sum(d > 0.005 for d in depths)
    assert f"more than 5 mm into the table: {deep} of {oracle} " in fingers
    inside = [r["object_penetration_m"] for r in records]
    assert all(0 <= d < 0.2 for d in inside)
    into_object = sum(d > 0.01 for d in inside)  # the protocol's max_penetration_m
    assert f"more than 10 mm into the object: {into_object} of {oracle} " in fingers
    strict = sum(r["success"] and t <= 0.005 and d <= 0.01 for r, t, d in zip(records, depths, inside))
    assert f"Strict SR (held, the plan clear of both): {100 * strict / oracle:.1f} % of {oracle}." in fingers


def test_a_free_palm_holds_more_ability_grasps(world: Path, cli, tmp_path: Path) -> None:
    """--palm free lets the Ability hand reach the human's fingertips (its one-DoF fingers cannot
    from the fixed offset): lower fingertip errors and more grasps that hold (tiny world,
    2026-12-17: 39 -> 57 % SR, 22-31 -> 5-8 mm)."""
    import numpy as np

    runs = {}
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
        sr = json.loads((out / "results.json").read_text())["aggregates"]["all"]["success_rate_pct"]
        tips = np.load(out / "ability.robot_grasps.npz")["tip_error_m"]
        runs[palm] = (sr["mean"], sr["se"], float(np.median(tips)))
    (fixed, fixed_se, fixed_tip), (free, free_se, free_tip) = runs["fixed"], runs["free"]
    assert free_tip < 0.5 * fixed_tip, runs
    assert free - fixed > 2 * max(fixed_se, free_se), runs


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
    fingers = (out / "fingers.md").read_text()
    assert f"Strict SR (held, the plan clear of both): {100 * strict / len(doc['grasps']):.1f} %" in fingers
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
    fingers = (tmp_path / "--clear---search-12" / "fingers.md").read_text()
    assert (
        f"Searched (execution/moves.py): {moves.count(0)} of {len(moves)} held as retargeted, "
        f"{later} by a later move, {moves.count(-1)} by none." in fingers
    )
