"""``hug bench``: predict on every HUG-Bench view and score the grasps with ``aria2mesh bench eval``.

The benchmark (docs/formats.md §9) is read through its files only: ``bench.json`` for the objects
and their splits, and its views (§9a) with one click per visible object. Every (view, object)
gets K grasps; they are moved into the bench world frame with the view's ``T_world_camera`` and
written as one world-frame grasps file with ``object_id`` and ``view_id``, which the
``aria2mesh`` command evaluates in a subprocess (the packages share files, not code).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import cast

import numpy as np
from tqdm import tqdm

from hug_grasp.errors import InputError
from hug_grasp.evaluation.aria2mesh import evaluate
from hug_grasp.evaluation.compare import pair_success
from hug_grasp.io.atomic import write_json
from hug_grasp.io.bench import read_bench
from hug_grasp.io.grasps import Grasps, write_grasps
from hug_grasp.io.observed_bench import ObservedEntry, entry_name, write_observed_bench
from hug_grasp.io.rgbd_frame import read_rgbd_frame
from hug_grasp.perception.observed_object import observe_object
from hug_grasp.prediction.frame import GraspPredictor, predict_frame


def predict_bench(
    predictor: GraspPredictor,
    bench: Path,
    *,
    split: str = "val",
    samples: int = 4,
    steps: int = 50,
    seed: int = 0,
    progress: bool = True,
    keep: int | None = None,
    draws: int = 1,
    verify: Path | None = None,
    workers: int = 1,
) -> Grasps:
    """World-frame grasps for every clicked object of ``split`` ("val", "test" or "all"):
    ``samples`` per object in sampling order, or, with ``keep``, the ``keep`` best of them by
    the geometric score against the view's depth (``prediction/ranking.py``; best first, with
    their scores): ``keep=1`` is the grasp a robot would execute. With ``verify`` (a work
    folder; needs ``keep``), the ranked samples that lift the object as its view sees it in
    simulation come first, those least inside the estimate first, then the rest in rank order
    (:func:`verified_orders`).

    ``draws`` > 1 repeats it with seeds ``seed, seed + 1, ...`` (each the same as a run with
    that ``seed``) and returns the draws one after the other: one draw's SR moves with its noise
    by about as much as with its views (docs/results.md)."""
    if keep is not None and not 1 <= keep <= samples:
        raise InputError(f"keep {keep}: expected 1..{samples} (the samples per object)", param="keep")
    if draws < 1:
        raise InputError(f"draws {draws}: expected at least 1", param="draws")
    if verify is not None and keep is None:
        raise InputError(
            "verify: needs keep (it re-orders the ranked samples before keeping them)", param="verify"
        )
    doc = read_bench(bench)
    if doc.get("hand_checksum") and doc["hand_checksum"] != predictor.hand_checksum:
        raise InputError(
            f"{Path(bench) / 'bench.json'}: benchmark hand {doc['hand_checksum'][:12]} is not "
            f"the checkpoint's hand {predictor.hand_checksum[:12]}"
        )
    splits = {o["name"]: o["split"] for o in doc["objects"]}
    jobs = [
        (view["file"], name, tuple(c))
        for view in doc["views"]
        for name, c in sorted(view["clicks"].items())
        if split == "all" or splits.get(name) == split
    ]
    if not jobs:
        raise InputError(f"{Path(bench) / 'bench.json'}: no clicked object in split {split!r}")
    objects = {o["name"]: o for o in doc["objects"]}
    parts: list[list[Grasps]] = [[] for _ in range(draws)]  # per draw, in job order
    seen: list[list[ObservedEntry | None]] = [[] for _ in range(draws)]  # with --verify, as parts
    rank = keep is not None
    for k, (file, name, click) in enumerate(tqdm(jobs, desc="bench predict", disable=not progress)):
        frame = read_rgbd_frame(Path(bench) / file)
        for d in range(draws):
            pred = predict_frame(
                predictor,
                frame,
                click,
                samples=samples,
                steps=steps,
                seed=seed + d + k,
                rank=rank,
                check_support=False,
            )
            g = pred.grasps.to_world()
            g.object_id = np.array([name] * len(g))
            g.view_id = np.array([file] * len(g))
            parts[d].append(g)
            if verify is not None:
                seen[d].append(observed_entry(pred, f"d{d}_v{k:04d}_", objects[name]))
    flat = [g for draw in parts for g in draw]
    if verify is not None:
        estimates = [e for draw in seen for e in draw]
        orders = verified_orders(Path(bench), doc, flat, estimates, verify, workers=workers)
        flat = [g.select(order) for g, order in zip(flat, orders, strict=True)]
    if keep is not None:
        flat = [g.select(np.arange(keep)) for g in flat]
    return Grasps.concatenate(flat)


def observed_entry(pred, prefix: str, source: dict) -> ObservedEntry | None:
    """The clicked object of a prediction as its view sees it (``perception/observed_object.py``),
    for the observed benchmark; None when the view shows too little of it."""
    if pred.support is None or pred.object_points is None:
        return None
    try:
        observed = observe_object(pred.object_points, pred.support)
    except InputError:
        return None
    T_world_object = pred.grasps.T_world_camera @ np.linalg.inv(observed.T_support_camera)
    name = entry_name(prefix, source["name"])
    return ObservedEntry(
        name, observed.vertices_support, observed.faces, T_world_object, observed.volume_m3, source
    )


def verified_orders(
    bench: Path,
    doc: dict,
    grasps: list[Grasps],
    seen: list[ObservedEntry | None],
    work: Path,
    *,
    workers: int = 1,
) -> list[np.ndarray]:
    """Per (view, object): its ranked samples' order with those that lift the observed object
    first, the shallowest first (the least penetration of the estimate at the grasp pose; ties
    in rank order), then the others in rank order (:func:`lifters_first`), as
    :func:`simulate_on_estimates` finds them; a view without an estimate keeps its rank order.

    Why the shallowest: a hand that starts deep inside an object is pushed out by the contact
    solver and may still lift it, a success by the paper's protocol that the strict SR rejects.
    Among 64 samples that lift the estimate, the shallowest holds as often as the best-ranked
    on the true objects and far more of its successes are strict (docs/results.md)."""
    outcomes = simulate_on_estimates(bench, doc, grasps, seen, work, workers=workers)
    return [
        np.arange(len(g)) if o is None else lifters_first(o.lifts, o.depth_m)
        for g, o in zip(grasps, outcomes, strict=True)
    ]


@dataclass(frozen=True)
class EstimateOutcome:
    """One (view, object)'s samples run on its estimate, in their given order."""

    lifts: np.ndarray  # (K,) bool: the sample lifted the estimate by the protocol
    depth_m: np.ndarray  # (K,) how deep the grasp pose starts inside the estimate (0: not in it)


def simulate_on_estimates(
    bench: Path,
    doc: dict,
    grasps: list[Grasps],
    seen: list[ObservedEntry | None],
    work: Path,
    *,
    workers: int = 1,
) -> list[EstimateOutcome | None]:
    """Per (view, object): every one of its world-frame ``grasps`` run by ``aria2mesh bench
    eval`` on the object as the view sees it, ``seen`` (None: no estimate, no simulation). The
    estimates become a benchmark with ``bench``'s hand and protocol (``io/observed_bench.py``,
    written to ``work/bench``, results in ``work/results``)."""
    outcomes: list[EstimateOutcome | None] = [None] * len(grasps)
    kept = [i for i, e in enumerate(seen) if e is not None]
    if not kept:
        return outcomes
    estimates = cast("list[ObservedEntry]", [seen[i] for i in kept])  # kept: those not None
    observed_bench = write_observed_bench(work / "bench", bench, doc, estimates)
    parts = []
    for i in kept:
        part = grasps[i].select(np.arange(len(grasps[i])))
        part.object_id = np.array([cast(ObservedEntry, seen[i]).name] * len(part))
        parts.append(part)
    path = write_grasps(work / "samples.grasps.npz", Grasps.concatenate(parts), source="hug bench --verify")
    evaluate(observed_bench, path, work / "results", "all", workers)
    owner = np.concatenate([np.full(len(p), i) for i, p in zip(kept, parts, strict=True)])
    holds, depth_m = np.zeros(len(owner), bool), np.zeros(len(owner))
    for r in json.loads((work / "results" / "results.json").read_text())["grasps"]:
        holds[r["grasp"]] = bool(r["success"])
        depth_m[r["grasp"]] = r["penetration_depth_m"] or 0.0  # None: not intersecting
    for i in kept:
        outcomes[i] = EstimateOutcome(holds[owner == i], depth_m[owner == i])
    return outcomes


def lifters_first(lifts: np.ndarray, depth_m: np.ndarray) -> np.ndarray:
    """The order of one view's ranked samples (given best-ranked first) after the simulation on
    its estimate: those that ``lifts`` it, by their ``depth_m`` inside it (shallowest first;
    ties keep rank order), then the rest in rank order."""
    lifters = np.flatnonzero(lifts)
    lifters = lifters[np.argsort(depth_m[lifters], kind="stable")]
    return np.concatenate([lifters, np.flatnonzero(~lifts)])


def run_bench(
    predictor: GraspPredictor,
    bench: Path,
    out: Path,
    *,
    split: str = "val",
    samples: int = 4,
    steps: int = 50,
    seed: int = 0,
    workers: int = 1,
    progress: bool = True,
    keep: int | None = None,
    draws: int = 1,
    verify: bool = False,
    produced_by: dict | None = None,
) -> dict:
    """Predict (:func:`predict_bench`), write ``OUT/predicted.grasps.npz`` and evaluate it into
    ``OUT/`` (results.json, report.md and the plot of aria2mesh); returns the ``all`` metric table.
    ``produced_by`` (what made the grasps: method, checkpoint, sampling) joins the grasps file's
    header under that key, with the split, samples, steps, keep, draws and verify of this run.
    With ``draws`` > 1 the table's SR is the mean over the draws, and ``OUT/draws.json``
    (:func:`draw_summary`) adds each draw's SR and the SE over views. With ``verify`` the
    observed benchmark and its results go to ``OUT/verify/``."""
    work = out / "verify" if verify else None
    grasps = predict_bench(
        predictor,
        bench,
        split=split,
        samples=samples,
        steps=steps,
        seed=seed,
        progress=progress,
        keep=keep,
        draws=draws,
        verify=work,
        workers=workers,
    )
    out.mkdir(parents=True, exist_ok=True)
    run = {"split": split, "samples": samples, "steps": steps, "keep": keep, "draws": draws, "verify": verify}
    path = write_grasps(
        out / "predicted.grasps.npz",
        grasps,
        seed=seed,
        source="hug bench",
        produced_by={**(produced_by or {}), **run},
    )
    table = evaluate(bench, path, out, split, workers)
    if draws > 1:
        records = json.loads((out / "results.json").read_text())["grasps"]
        summary = draw_summary(grasps, records, [seed + d for d in range(draws)])
        write_json(out / "draws.json", summary)
        table = {**table, "draws": summary}
    return table


def draw_summary(grasps: Grasps, records: list[dict], seeds: list[int]) -> dict:
    """SR per draw of a :func:`predict_bench` result (its draws one after the other, in
    ``seeds`` order) from ``aria2mesh bench eval``'s per-grasp records, and the mean over draws
    with its SE over the (view, object) pairs (each pair's success averaged over its draws and
    samples first: the draws of one view are not independent of each other)."""
    success = np.zeros(len(grasps))
    for r in records:
        success[r["grasp"]] = 100.0 * bool(r["success"])
    per_draw = success.reshape(len(seeds), -1)
    per_pair = np.array(list(pair_success(grasps, records).values()))
    se = per_pair.std(ddof=1) / np.sqrt(len(per_pair)) if len(per_pair) > 1 else 0.0
    return {
        "seeds": seeds,
        "success_rate_pct_per_draw": [round(float(v), 2) for v in per_draw.mean(1)],
        "success_rate_pct": {"mean": float(success.mean()), "se_over_views": float(se)},
        "sd_between_draws_pct": float(per_draw.mean(1).std(ddof=1)),
        "views": len(per_pair),
    }
