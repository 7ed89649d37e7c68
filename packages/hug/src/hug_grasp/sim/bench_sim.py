"""``hug sim``: retargeted grasps of HUG-Bench objects executed by a robot hand in MuJoCo, the
per-grasp outcomes written as ``OUT/records.json`` (``hug.grasp_records``) and scored by
``aria2mesh bench score`` into the results layout of ``bench eval`` (docs/formats.md §9), so
robot and human grasps are aggregated and reported by one piece of code.

Grasps (``hug.robot_grasps``, bench world frame, ``object_id`` set) are mapped into each
object's simulation frame by ``T_sim_object · T_world_object⁻¹`` (the settled rest pose times
the inverse of the object's pose in bench.json), planned and executed. ``contact_error_m``,
``penetration_depth_m`` and ``miss_distance_m`` are measured on the robot's own collision
geometry at the end of the approach; ``penetration_volume_pct`` is not computed (null).
``table_penetration_m`` is how deep the planned grasp pose, placed kinematically, puts the hand
into the table: the retargeting does not know the table, and the simulation executes such a
pose only because the table pushes the hand up.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import replace
from pathlib import Path

import numpy as np
from tqdm import tqdm

from hug_grasp.errors import InputError
from hug_grasp.evaluation.aria2mesh import score
from hug_grasp.execution.clear import cleared_plan
from hug_grasp.execution.clearance import MAX_DEPTH_M
from hug_grasp.execution.grasp_sim import RobotGraspSim, SimProtocol
from hug_grasp.execution.moves import MOVES
from hug_grasp.execution.plan import PlanLimits, plan_grasp
from hug_grasp.execution.search import search_grasp
from hug_grasp.io.atomic import write_json
from hug_grasp.io.bench import object_asset, read_bench
from hug_grasp.io.robot_grasps import RobotGrasps
from hug_grasp.robots.config import RobotHandConfig


def simulate_bench(
    bench: Path,
    grasps: RobotGrasps,
    config: RobotHandConfig,
    out: Path,
    *,
    split: str = "all",
    grasps_file: str = "",
    progress: bool = True,
    clear: bool = False,
    search: int = 0,
) -> dict:
    """Simulate every grasp of an object in ``split``; writes OUT/records.json, then aria2mesh's
    OUT/results.json, report.md and plot; returns the ``all`` metric table. With ``clear``, each
    grasp pose is first cleared out of the object and the table (``execution/clear.py``, with
    the protocol's ``max_penetration_m``). With ``search`` > 0, each grasp is the first of
    its first ``search`` moves that holds (``execution/search.py``: the robot hand's own oracle
    on the mesh)."""
    doc = read_bench(bench)
    if grasps.frame != "world" or grasps.object_id is None:
        raise InputError(
            f"{grasps_file or 'grasps'}: expected world-frame grasps with object_id (hug bench / oracle "
            "grasps)"
        )
    objects = {o["name"]: o for o in doc["objects"]}
    unknown = sorted(set(grasps.object_id) - set(objects))
    if unknown:
        raise InputError(f"{grasps_file or 'grasps'}: object {unknown[0]!r} is not in {bench / 'bench.json'}")
    protocol = SimProtocol.from_bench(doc.get("protocol", {}))
    limits, max_object_m = PlanLimits(lift_m=protocol.lift_m), protocol.max_penetration_m
    rows = [k for k in range(len(grasps)) if split == "all" or objects[grasps.object_id[k]]["split"] == split]
    by_object = defaultdict(list)
    for k in rows:
        by_object[str(grasps.object_id[k])].append(k)
    records = []
    bar = tqdm(total=len(rows), desc=f"sim {config.name}", disable=not progress)
    for name, ks in by_object.items():
        info = objects[name]
        sim = RobotGraspSim(object_asset(bench, info) / "object.xml", config, protocol)
        T = sim.object_rest_pose @ np.linalg.inv(np.asarray(info["T_world_object"], np.float64))
        moved = replace(grasps, T_robot=T @ grasps.T_robot, T_pregrasp=T @ grasps.T_pregrasp)
        for k in ks:
            found = None
            if search:
                found = search_grasp(
                    sim,
                    moved,
                    k,
                    config,
                    limits,
                    clear_object_m=max_object_m if clear else None,
                    moves=MOVES[:search],
                )
                outcome, pose = found.outcome, found.pose
            elif clear:
                plan, pose = cleared_plan(sim, moved, k, config, limits, max_object_m=max_object_m)
                outcome = sim.run(plan)
            else:
                outcome, pose = sim.run(plan_grasp(moved, k, config, limits)), None
            intersecting = outcome.penetration_depth_m > 1e-3
            records.append(
                {
                    "grasp": k,
                    "object": name,
                    "success": outcome.success,
                    "stage": outcome.stage,
                    "object_rise_m": outcome.object_rise_m,
                    "contact_error_m": outcome.contact_error_m,
                    "intersecting": intersecting,
                    "penetration_depth_m": outcome.penetration_depth_m if intersecting else None,
                    "miss_distance_m": None if intersecting else outcome.miss_distance_m,
                    "penetration_volume_pct": None,
                    "reachable": bool(grasps.reachable[k]),
                    "table_penetration_m": outcome.table_penetration_m,
                    "object_penetration_m": outcome.object_penetration_m,
                    **(cleared_fields(pose) if pose else {}),
                    **({"search_move": found.move, "search_tried": found.tried} if found else {}),
                }
            )
            bar.update()
    bar.close()
    records.sort(key=lambda r: r["grasp"])
    out.mkdir(parents=True, exist_ok=True)
    doc = {
        "format": "hug.grasp_records",
        "version": 1,
        "source": grasps_file,
        "split": split,
        "robot": config.name,
        "simulator": "hug sim (MuJoCo)",
        "cleared": clear,
        "searched": search,
        "title": f"HUG-Bench results: {config.name} hand (simulated)",
        "grasps": records,
    }
    write_json(out / "records.json", doc)
    table = score(bench, out / "records.json", out)
    (out / "fingers.md").write_text(finger_breakdown(records, grasps, config, max_object_m))
    write_json(out / "summary.json", sim_summary(records, max_object_m))
    return table


def depth_limits(object_deep_m: float, deep_m: float) -> list[tuple[str, str, float]]:
    """(what, record field, limit m) of the two depths a planned pose is checked against."""
    return [("table", "table_penetration_m", deep_m), ("object", "object_penetration_m", object_deep_m)]


def deep_poses(records: list[dict], object_deep_m: float, deep_m: float = MAX_DEPTH_M) -> dict:
    """Per grasp (bool arrays): planned poses deeper than ``deep_m`` into the table and deeper
    than ``object_deep_m`` (the protocol's ``max_penetration_m``) into the object."""
    return {
        what: np.array([r.get(key, 0.0) for r in records]) > limit
        for what, key, limit in depth_limits(object_deep_m, deep_m)
    }


def sim_summary(records: list[dict], object_deep_m: float, deep_m: float = MAX_DEPTH_M) -> dict:
    """``summary.json`` (``hug.sim_summary`` v1, docs/formats.md): the counts that fingers.md
    reports, for tools and tests: grasps, held, the poses too deep into the table and into the
    object (:func:`deep_poses`), the strict SR (held, the plan clear of both), and for a searched
    run how many held as retargeted (move 0), by a later move, or by none."""
    success = np.array([r["success"] for r in records], bool)
    deep = deep_poses(records, object_deep_m, deep_m)
    clear = ~deep["table"] & ~deep["object"]
    doc = {
        "format": "hug.sim_summary",
        "version": 1,
        "grasps": len(records),
        "held": int(success.sum()),
        "table_deep_m": deep_m,
        "table_deep": int(deep["table"].sum()),
        "object_deep_m": object_deep_m,
        "object_deep": int(deep["object"].sum()),
        "strict_success_rate_pct": float(100 * (success & clear).mean()) if len(records) else 0.0,
    }
    moves = [r["search_move"] for r in records if "search_move" in r]
    if moves:
        doc["search"] = {
            "held_as_retargeted": moves.count(0),
            "held_by_a_later_move": sum(m > 0 for m in moves),
            "held_by_none": moves.count(-1),
        }
    return doc


def cleared_fields(pose) -> dict:
    """The record fields of a grasp pose cleared before it ran (``execution/clear.py``)."""
    return {"cleared_opened": pose.opened, "cleared_back_m": pose.backed_m, "cleared_left_m": pose.depth_m}


def finger_breakdown(
    records: list[dict], grasps: RobotGrasps, config: RobotHandConfig, object_deep_m: float
) -> str:
    """Markdown: per finger, the retargeting's fingertip error over successful and failed grasps
    and how often a grasp with that fingertip more than 20 mm off succeeded, then the failure
    stages of the grasps with every fingertip within 20 mm (failures the retargeting did not
    cause), then the planned poses too deep into the table or the object (:func:`table_lines`)."""
    rows = [r["grasp"] for r in records]
    errors = grasps.tip_error_m[rows] * 1000  # (N, fingers) mm
    success = np.array([r["success"] for r in records], bool)
    lines = [
        f"# {config.name}: failures by finger",
        "",
        "| finger | median tip error, successes mm | ... failures mm | grasps > 20 mm off | their SR % |",
        "|---|---:|---:|---:|---:|",
    ]

    def median(x: np.ndarray) -> str:
        return f"{np.median(x):.1f}" if len(x) else "–"

    for k, finger in enumerate(config.tip_links):
        far = errors[:, k] > 20
        sr = f"{100 * success[far].mean():.0f}" if far.any() else "–"
        ok, failed = median(errors[success, k]), median(errors[~success, k])
        lines.append(f"| {finger} | {ok} | {failed} | {int(far.sum())} | {sr} |")
    near = (errors <= 20).all(1) & ~success
    stages: dict[str, int] = defaultdict(int)
    for r, keep in zip(records, near, strict=True):
        if keep:
            stages[r["stage"]] += 1
    lines += [
        "",
        "Failures with every fingertip within 20 mm, by stage:",
        "",
        "| stage | grasps |",
        "|---|---:|",
    ]
    lines += [f"| {stage} | {n} |" for stage, n in sorted(stages.items())] or ["| – | 0 |"]
    return "\n".join(lines + table_lines(records, object_deep_m) + search_lines(records)) + "\n"


def search_lines(records: list[dict]) -> list[str]:
    """Markdown lines, for searched grasps (``hug sim --search``): how many held as retargeted,
    how many by a later move, how many by none, and the moves that held most often."""
    moves = [r["search_move"] for r in records if "search_move" in r]
    if not moves:
        return []
    kept = defaultdict(int)
    for m in moves:
        if m > 0:
            kept[m] += 1
    common = ", ".join(f"{m} ({n})" for m, n in sorted(kept.items(), key=lambda x: -x[1])[:5])
    return [
        "",
        f"Searched (execution/moves.py): {moves.count(0)} of {len(moves)} held as retargeted, "
        f"{sum(kept.values())} by a later move, {moves.count(-1)} by none. "
        f"The moves that held most often (index, grasps): {common or '–'}.",
    ]


def table_lines(records: list[dict], object_deep_m: float, deep_m: float = MAX_DEPTH_M) -> list[str]:
    """Markdown lines: how many planned grasp poses put the hand deeper than ``deep_m`` into the
    table, and deeper than ``object_deep_m`` (the protocol's ``max_penetration_m``) into the
    object, with the SR of those and of the rest; then the strict SR: held, with the plan clear
    of both. Such a pose is not what the simulation executes (the contacts and the palm's soft
    weld push the hand out), nor what an arm could reach: it would drive into the table, or
    shove the object. `hug execute` does not run the first kind (the same ``MAX_DEPTH_M``)."""
    success = np.array([r["success"] for r in records], bool)
    deep = deep_poses(records, object_deep_m, deep_m)

    def sr(mask: np.ndarray) -> str:
        return f"{100 * success[mask].mean():.1f}" if mask.any() else "–"

    lines = [""]
    for what, key, limit in depth_limits(object_deep_m, deep_m):
        depth = np.array([r.get(key, 0.0) for r in records])
        mask = deep[what]
        lines.append(
            f"Planned grasp poses that put the hand more than {limit * 1000:.0f} mm into the {what}: "
            f"{int(mask.sum())} of {len(records)} (SR {sr(mask)} %; the rest {sr(~mask)} %). "
            + (f"Median depth of those: {1000 * np.median(depth[mask]):.1f} mm." if mask.any() else "")
        )
    strict = sim_summary(records, object_deep_m, deep_m)["strict_success_rate_pct"]
    lines.append(f"Strict SR (held, the plan clear of both): {strict:.1f} % of {len(records)}.")
    return lines
