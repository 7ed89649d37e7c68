"""Evaluating grasps on a benchmark: protocol rollouts and metrics per object, then aggregates.

Work is split by object (one simulation model per object); objects run in a process pool and
each object's grasps in one batched rollout, so results do not depend on the number of workers.
"""

from __future__ import annotations

import dataclasses
import math
import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
from tqdm import tqdm

from aria2mesh.bench.metrics import MetricComputer
from aria2mesh.bench.protocol import GraspSim, ProtocolParams
from aria2mesh.errors import InputError
from aria2mesh.io.atomic import write_json
from aria2mesh.io.canonical_hand import load_canonical_hand
from aria2mesh.io.grasps import Grasps


@dataclass(frozen=True)
class ObjectJob:
    """Everything one worker needs for one object; grasps already in the object's bench frame."""

    name: str
    object_dir: Path
    hand_file: Path
    sim_hand_dir: Path
    T_world_object: np.ndarray  # object placement in the bench world (scene) frame
    wrist_pos: np.ndarray
    wrist_rot: np.ndarray
    fingers: np.ndarray
    params: ProtocolParams


def to_sim_frame(
    sim: GraspSim,
    t_world_object: np.ndarray,
    pos: np.ndarray,
    rot: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Bench-world grasps -> the single-object simulation frame (object settled at its rest pose)."""
    t = sim.object_rest_pose @ np.linalg.inv(t_world_object)
    return pos @ t[:3, :3].T + t[:3, 3], t[:3, :3] @ rot


def evaluate_object(job: ObjectJob) -> list[dict]:
    hand = load_canonical_hand(job.hand_file)
    sim = GraspSim(job.object_dir / "object.xml", job.sim_hand_dir, hand, job.params)
    pos, rot = to_sim_frame(sim, job.T_world_object, job.wrist_pos, job.wrist_rot)
    outcomes = sim.run(pos, rot, job.fingers, hand["palm_axes"])
    mesh = trimesh.load(job.object_dir / "visual.obj", force="mesh")
    assert isinstance(mesh, trimesh.Trimesh)  # force="mesh" flattens the file into one Trimesh
    mesh.apply_transform(sim.object_rest_pose)
    metrics = MetricComputer(hand, mesh)(rot, pos, job.fingers)
    return [
        {
            "object": job.name,
            "success": o.success,
            "stage": o.stage,
            **strict_outcome(o.success, o.stage, mt.penetration_depth_m, job.params),
            "object_rise_m": o.object_rise_m,
            **dataclasses.asdict(mt),
        }
        for o, mt in zip(outcomes, metrics, strict=True)
    ]


def strict_outcome(
    success: bool, stage: str, penetration_depth_m: float | None, params: ProtocolParams
) -> dict:
    """The strict test (protocol module docstring): the paper's, and no deep penetration."""
    deep = penetration_depth_m is not None and penetration_depth_m > params.max_penetration_m
    if success and deep:
        return {"strict_success": False, "strict_stage": "deep_penetration"}
    return {"strict_success": success, "strict_stage": stage}


def run_jobs(jobs: list[ObjectJob], workers: int = 1, progress: bool = True) -> list[list[dict]]:
    bar = tqdm(total=len(jobs), desc="objects", unit="obj", disable=not progress)
    if workers > 1:
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
            futures = [pool.submit(evaluate_object, j) for j in jobs]
            out = []
            for f in futures:
                out.append(f.result())
                bar.update()
    else:
        out = []
        for j in jobs:
            out.append(evaluate_object(j))
            bar.update()
    bar.close()
    return out


def grasps_in_world(grasps: Grasps) -> Grasps:
    """Camera-frame grasps moved into the bench world frame with their T_world_camera."""
    if grasps.frame == "world":
        return grasps
    t = grasps.T_world_camera
    assert t is not None  # camera-frame grasps carry it (read_grasps refuses them without)
    g = grasps.subset(np.arange(len(grasps)))
    g.wrist_position = grasps.wrist_position @ t[:3, :3].T + t[:3, 3]
    g.wrist_rotation = t[:3, :3] @ grasps.wrist_rotation
    g.landmarks = grasps.landmarks @ t[:3, :3].T + t[:3, 3]
    g.frame = "world"
    return g


# --- aggregation ---------------------------------------------------------------------------------


def mean_se(values: list[float]) -> dict:
    """Mean and standard error (sample std / sqrt n); SE is 0 for a single value, None when empty."""
    v = [x for x in values if x is not None]
    if not v:
        return {"mean": None, "se": None, "n": 0}
    mean = float(np.mean(v))
    se = float(np.std(v, ddof=1) / math.sqrt(len(v))) if len(v) > 1 else 0.0
    return {"mean": mean, "se": se, "n": len(v)}


def aggregate(records: list[dict]) -> dict:
    """The paper's metrics over a set of grasp records (lengths in metres, percentages in %)."""
    by_object: dict[str, list[dict]] = {}
    for r in records:
        by_object.setdefault(r["object"], []).append(r)
    return {
        "grasps": len(records),
        "objects": len(by_object),
        "success_rate_pct": mean_se([100.0 * r["success"] for r in records]),
        "strict_success_rate_pct": mean_se([100.0 * r.get("strict_success", r["success"]) for r in records]),
        "objects_with_success": sum(any(r["success"] for r in rs) for rs in by_object.values()),
        "contact_error_m": mean_se([r["contact_error_m"] for r in records]),
        "intersection_pct": mean_se([100.0 * r["intersecting"] for r in records]),
        "penetration_depth_m": mean_se([r["penetration_depth_m"] for r in records if r["intersecting"]]),
        "miss_distance_m": mean_se([r["miss_distance_m"] for r in records if not r["intersecting"]]),
        "penetration_volume_pct": mean_se([r["penetration_volume_pct"] for r in records]),
    }


def group_aggregates(records: list[dict], objects: dict[str, dict]) -> dict:
    groups: dict[str, dict] = {"all": aggregate(records)}
    for key in ("split", "category", "size"):
        values = sorted({objects[r["object"]][key] for r in records})
        groups[key] = {v: aggregate([r for r in records if objects[r["object"]][key] == v]) for v in values}
    groups["object"] = {
        name: aggregate([r for r in records if r["object"] == name])
        for name in sorted({r["object"] for r in records})
    }
    return groups


def check_object_ids(grasps: Grasps, objects: dict[str, dict], path: Path) -> None:
    if grasps.object_id is None:
        raise InputError(f"{path}: grasps need an object_id per grasp to be evaluated on a benchmark")
    unknown = sorted(set(map(str, grasps.object_id)) - set(objects))
    if unknown:
        raise InputError(f"{path}: unknown object ids {', '.join(unknown[:5])} (not in the benchmark)")


def evaluate(
    bench: Path,
    grasps: Grasps,
    grasps_path: Path,
    out: Path,
    *,
    split: str = "all",
    workers: int = 1,
    progress: bool = True,
    title: str = "HUG-Bench results",
) -> dict:
    """Run the protocol on every grasp of the chosen split; write results.json, report.md, plots."""
    from aria2mesh.bench.benchmark import bench_file, object_asset, read_bench

    doc = read_bench(bench)
    objects = {o["name"]: o for o in doc["objects"]}
    check_object_ids(grasps, objects, grasps_path)
    if grasps.hand_checksum and grasps.hand_checksum != doc["hand_checksum"]:
        raise InputError(f"{grasps_path}: hand_checksum differs from the benchmark's canonical hand")
    world = grasps_in_world(grasps)
    ids = np.asarray(world.object_id).astype(str)
    names = [
        n for n in sorted(objects) if (split == "all" or objects[n]["split"] == split) and (ids == n).any()
    ]
    if not names:  # empty results would read as a score
        raise InputError(
            f"{grasps_path}: none of its {len(grasps)} grasps is for an object of split {split!r}: nothing "
            "to evaluate"
        )
    params = ProtocolParams.from_bench(doc.get("protocol", {}), f"{Path(bench) / 'bench.json'}: protocol")
    jobs, index = [], []
    for n in names:
        sel = np.nonzero(ids == n)[0]
        index.append(sel)
        jobs.append(
            ObjectJob(
                n,
                object_asset(bench, objects[n]),
                bench_file(bench, doc, "hand"),
                bench / "sim_hand",
                np.array(objects[n]["T_world_object"]),
                world.wrist_position[sel],
                world.wrist_rotation[sel],
                world.finger_rotations[sel],
                params,
            )
        )
    per_object = run_jobs(jobs, workers, progress)
    records = []
    for sel, recs in zip(index, per_object, strict=True):
        for i, r in zip(sel, recs, strict=True):
            records.append({"grasp": int(i), **r})
    return write_results(bench, doc, records, out, str(grasps_path), split=split, title=title)


def write_results(
    bench: Path,
    doc: dict,
    records: list[dict],
    out: Path,
    source: str,
    *,
    split: str,
    title: str,
    **extra: object,
) -> dict:
    """Aggregate per-grasp records (by split, category, size and object) and write
    OUT/results.json (``hug.bench_results``), report.md and the SR plot; ``extra`` fields (e.g.
    ``robot``) go into results.json. Shared by ``bench eval`` and ``bench score``."""
    from aria2mesh.bench.report import markdown, plot_sr
    from aria2mesh.io.atomic import atomic_path

    objects = {o["name"]: o for o in doc["objects"]}
    records = sorted(records, key=lambda r: r["grasp"])
    groups = group_aggregates(records, objects) if records else {}
    stages: dict[str, int] = {}
    for r in records:
        stages[r["stage"]] = stages.get(r["stage"], 0) + 1
    result = {
        "format": "hug.bench_results",
        "version": 1,
        "bench": str(bench),
        "grasps_file": source,
        "split": split,
        "protocol": doc["protocol"],
        **extra,
        "aggregates": groups,
        "stages": stages,
        "grasps": records,
    }
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "results.json", result, sort_keys=True)
    if records:
        with atomic_path(out / "report.md") as tmp:
            tmp.write_text(markdown(title, groups, stages))
        plot_sr(groups, out / "sr_by_category_size.png")
    return result


def score_records(bench: Path, records_path: Path, out: Path) -> dict:
    """``bench score``: results of grasps simulated elsewhere (``hug.grasp_records``, e.g. a robot
    hand in ``hug sim``), aggregated and reported exactly as ``bench eval`` does."""
    from aria2mesh.bench.benchmark import read_bench
    from aria2mesh.io.grasp_records import read_grasp_records

    doc = read_bench(bench)
    header, records = read_grasp_records(records_path, {o["name"] for o in doc["objects"]})
    title = header.get("title") or "HUG-Bench results"
    extra = {k: header[k] for k in ("robot", "simulator") if k in header}
    return write_results(
        bench,
        doc,
        records,
        out,
        str(header.get("source", records_path)),
        split=header.get("split", "all"),
        title=title,
        **extra,
    )


def shifted(grasps: Grasps, palm_axes: np.ndarray, delta_m: float) -> Grasps:
    """Every grasp moved by delta along each of its three palm (wrist) axes at once."""
    g = grasps.subset(np.arange(len(grasps)))
    direction = (grasps.wrist_rotation @ palm_axes).sum(-1)  # x + y + z of each palm frame
    g.wrist_position = grasps.wrist_position + delta_m * direction
    g.landmarks = grasps.landmarks + delta_m * direction[:, None]
    return g


def offset_study(
    bench: Path, out: Path, deltas_cm: list[float], workers: int = 1, progress: bool = True
) -> dict:
    """Oracle SR against the wrist offset, by size; writes offset_study.json and a plot."""
    from aria2mesh.bench.benchmark import bench_file, read_bench
    from aria2mesh.bench.report import plot_offset
    from aria2mesh.io.grasps import read_grasps

    doc = read_bench(bench)
    oracle_path = bench_file(bench, doc, "oracle")
    oracle = read_grasps(oracle_path)
    axes = load_canonical_hand(bench_file(bench, doc, "hand"))["palm_axes"]
    by_size: dict[str, list[dict]] = {}
    overall = []
    for d in deltas_cm:
        res = evaluate(
            bench,
            shifted(oracle, axes, d / 100.0),
            oracle_path,
            out / f"delta_{d:g}cm",
            split="all",
            workers=workers,
            progress=progress,
            title=f"Oracle grasps shifted by {d:g} cm per axis",
        )
        overall.append(res["aggregates"]["all"])
        for size, agg in res["aggregates"]["size"].items():
            by_size.setdefault(size, []).append(agg)
    plot_offset(deltas_cm, by_size, out / "offset_study.png")
    study = {
        "format": "hug.offset_study",
        "version": 1,
        "deltas_cm": deltas_cm,
        "all": overall,
        "by_size": by_size,
    }
    write_json(out / "offset_study.json", study, sort_keys=True)
    return study
