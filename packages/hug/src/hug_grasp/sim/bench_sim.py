"""``hug sim``: retargeted grasps of HUG-Bench objects executed by a robot hand in MuJoCo,
written in the results layout of ``aria2mesh bench eval`` (docs/formats.md §9).

Grasps (``hug.robot_grasps``, bench world frame, ``object_id`` set) are mapped into each
object's simulation frame by ``T_sim_object · T_world_object⁻¹`` (the settled rest pose times
the inverse of the object's pose in bench.json), planned and executed. ``contact_error_m``,
``penetration_depth_m`` and ``miss_distance_m`` are measured on the robot's own collision
geometry at the end of the approach; ``penetration_volume_pct`` is not computed (null).
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import replace
from pathlib import Path

import numpy as np
from tqdm import tqdm

from hug_grasp.errors import InputError
from hug_grasp.execution.plan import PlanLimits, plan_grasp
from hug_grasp.io.atomic import write_json
from hug_grasp.io.bench import read_bench
from hug_grasp.io.robot_grasps import RobotGrasps
from hug_grasp.robots.config import RobotHandConfig
from hug_grasp.sim.grasp_sim import RobotGraspSim


def _stat(values: list[float]) -> dict:
    v = np.asarray([x for x in values if x is not None], np.float64)
    if not len(v):
        return {"mean": None, "se": None, "n": 0}
    se = float(v.std(ddof=1) / np.sqrt(len(v))) if len(v) > 1 else 0.0
    return {"mean": float(v.mean()), "se": se, "n": len(v)}


def metric_table(records: list[dict]) -> dict:
    objects = {r["object"] for r in records}
    return {
        "grasps": len(records),
        "objects": len(objects),
        "objects_with_success": len({r["object"] for r in records if r["success"]}),
        "success_rate_pct": _stat([100.0 * r["success"] for r in records]),
        "contact_error_m": _stat([r["contact_error_m"] for r in records]),
        "intersection_pct": _stat([100.0 * r["intersecting"] for r in records]),
        "penetration_depth_m": _stat([r["penetration_depth_m"] for r in records if r["intersecting"]]),
        "miss_distance_m": _stat([r["miss_distance_m"] for r in records if not r["intersecting"]]),
        "penetration_volume_pct": _stat([]),
    }


def simulate_bench(
    bench: Path,
    grasps: RobotGrasps,
    config: RobotHandConfig,
    out: Path,
    split: str = "all",
    grasps_file: str = "",
    progress: bool = True,
) -> dict:
    """Simulate every grasp of an object in ``split``; writes OUT/results.json and report.md."""
    doc = read_bench(bench)
    if grasps.frame != "world" or grasps.object_id is None:
        raise InputError(
            "--robot-grasps: expected world-frame grasps with object_id (hug bench / oracle grasps)"
        )
    objects = {o["name"]: o for o in doc["objects"]}
    unknown = sorted(set(grasps.object_id) - set(objects))
    if unknown:
        raise InputError(f"--robot-grasps: object {unknown[0]!r} is not in {bench / 'bench.json'}")
    protocol = doc.get("protocol", {})
    limits = PlanLimits(lift_m=float(protocol.get("lift_m", 0.5)))
    rows = [k for k in range(len(grasps)) if split == "all" or objects[grasps.object_id[k]]["split"] == split]
    by_object = defaultdict(list)
    for k in rows:
        by_object[str(grasps.object_id[k])].append(k)
    records = []
    bar = tqdm(total=len(rows), desc=f"sim {config.name}", disable=not progress)
    for name, ks in by_object.items():
        info = objects[name]
        sim = RobotGraspSim(
            Path(info["asset"]) / "object.xml",
            config,
            float(protocol.get("settle_s", 0.5)),
            float(protocol.get("lifted_m", 0.1)),
        )
        T = sim.object_rest_pose @ np.linalg.inv(np.asarray(info["T_world_object"], np.float64))
        moved = replace(grasps, T_robot=T @ grasps.T_robot, T_pregrasp=T @ grasps.T_pregrasp)
        for k in ks:
            outcome = sim.run(plan_grasp(moved, k, config, limits), float(protocol.get("final_hold_s", 0.2)))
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
                }
            )
            bar.update()
    bar.close()
    records.sort(key=lambda r: r["grasp"])
    aggregates: dict = {}
    if records:
        aggregates["all"] = metric_table(records)
        for key in ("split", "category", "size"):
            groups = defaultdict(list)
            for r in records:
                groups[str(objects[r["object"]][key])].append(r)
            aggregates[key] = {g: metric_table(v) for g, v in sorted(groups.items())}
        aggregates["object"] = {
            o: metric_table([r for r in records if r["object"] == o]) for o in sorted(by_object)
        }
    stages: dict[str, int] = defaultdict(int)
    for r in records:
        stages[r["stage"]] += 1
    result = {
        "format": "hug.bench_results",
        "version": 1,
        "bench": str(bench),
        "grasps_file": grasps_file,
        "split": split,
        "protocol": protocol,
        "robot": config.name,
        "grasps": records,
        "stages": dict(sorted(stages.items())),
        "aggregates": aggregates,
    }
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "results.json", result)
    if records:
        (out / "report.md").write_text(_report(result))
    return aggregates.get("all", {})


def _report(result: dict) -> str:
    def cell(stat: dict, scale: float = 1.0) -> str:
        return "–" if stat["mean"] is None else f"{stat['mean'] * scale:.1f} ± {stat['se'] * scale:.1f}"

    lines = [
        f"# HUG-Bench results: {result['robot']} hand (simulated)",
        "",
        "| group | grasps | SR % | objects ≥ 1 success | contact err mm |",
        "|---|---:|---:|---:|---:|",
    ]
    agg = result["aggregates"]
    groups = [("all", agg["all"])] + [
        (f"{k}: {g}", t) for k in ("split", "category", "size") for g, t in agg[k].items()
    ]
    for name, t in groups:
        lines.append(
            f"| {name} | {t['grasps']} | {cell(t['success_rate_pct'])} |"
            f" {t['objects_with_success']} | {cell(t['contact_error_m'], 1000)} |"
        )
    lines += [
        "",
        "| stage | grasps |",
        "|---|---:|",
        *(f"| {s} | {n} |" for s, n in result["stages"].items()),
    ]
    return "\n".join(lines) + "\n"
