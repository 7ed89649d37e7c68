"""``hug compare``: two ``hug bench`` results on the same views, paired view by view.

Two methods (or checkpoints, or draws) scored on the same benchmark views differ by less than
either SR's standard error suggests, because the views that are hard for one are hard for the
other. The paired difference removes that shared part:

    s_m(p) = mean success (0 or 100) of method m's grasps on (view, object) pair p,
             over its samples and draws
    d(p)   = s_B(p) − s_A(p)
    Δ      = mean_p d(p),   SE(Δ) = std_p(d, ddof=1) / √P

over the P pairs both results score. A results folder is what ``hug bench -o`` writes: its
``predicted.grasps.npz`` names every grasp's view and object, its ``results.json`` (aria2mesh's
``hug.bench_results``) holds every grasp's outcome by row.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from hug_grasp.errors import InputError
from hug_grasp.io.grasps import Grasps, read_grasps


def pair_success(grasps: Grasps, records: list[dict], key: str = "success") -> dict[tuple[str, str], float]:
    """Mean of ``key`` (× 100) per (view, object) pair over its grasps, from the per-grasp
    records of ``aria2mesh bench eval`` (any order; ``grasp`` is the row in ``grasps``)."""
    if grasps.view_id is None or grasps.object_id is None:
        raise InputError("the grasps carry no view_id/object_id: expected a 'hug bench' grasps file")
    success = np.full(len(grasps), np.nan)
    for r in records:
        success[r["grasp"]] = 100.0 * bool(r[key])
    scored = ~np.isnan(success)
    pairs = np.stack([grasps.view_id, grasps.object_id], 1)[scored]
    keys, inverse = np.unique(pairs, axis=0, return_inverse=True)
    means = np.bincount(inverse.ravel(), success[scored]) / np.bincount(inverse.ravel())
    return {(str(v), str(o)): float(m) for (v, o), m in zip(keys, means, strict=True)}


def read_results(folder: Path) -> tuple[Grasps, list[dict]]:
    """The grasps and per-grasp records of a ``hug bench`` results folder."""
    grasps_file, results_file = folder / "predicted.grasps.npz", folder / "results.json"
    for f in (grasps_file, results_file):
        if not f.is_file():
            raise InputError(f"{f}: not found; expected a 'hug bench -o' results folder")
    try:
        records = json.loads(results_file.read_text())["grasps"]
        rows = [int(r["grasp"]) for r in records]
    except (ValueError, KeyError, TypeError) as e:
        raise InputError(f"{results_file}: expected hug.bench_results with a 'grasps' list ({e})") from None
    grasps = read_grasps(grasps_file)
    if rows and max(rows) >= len(grasps):
        raise InputError(f"{results_file}: records name grasp rows beyond the {len(grasps)} of {grasps_file}")
    return grasps, records


def _stat(values: np.ndarray) -> dict:
    se = float(values.std(ddof=1) / np.sqrt(len(values))) if len(values) > 1 else 0.0
    return {"mean": float(values.mean()), "se": se}


def compare(a: Path, b: Path) -> dict:
    """The paired comparison of results folder ``b`` against ``a`` (module docstring), for the
    paper's SR and the strict SR. Both must score the same (view, object) pairs."""
    results = [read_results(a), read_results(b)]
    tables = {key: [pair_success(g, r, key) for g, r in results] for key in ("success", "strict_success")}
    pa, pb = (set(t) for t in tables["success"])
    if pa != pb:
        only_a, only_b = sorted(pa - pb), sorted(pb - pa)
        example = (only_a or only_b)[0]
        raise InputError(
            f"{a} and {b} score different views: {len(only_a)} (view, object) pairs only in the first, "
            f"{len(only_b)} only in the second (e.g. {example[0]} / {example[1]}); expected the same "
            "benchmark and split"
        )
    pairs = sorted(pa)
    out: dict = {
        "format": "hug.bench_comparison",
        "version": 1,
        "a": str(a),
        "b": str(b),
        "views": len(pairs),
    }
    for key, (ta, tb) in tables.items():
        sa, sb = np.array([ta[p] for p in pairs]), np.array([tb[p] for p in pairs])
        d = sb - sa
        out[key] = {
            "a_pct": _stat(sa),
            "b_pct": _stat(sb),
            "b_minus_a_points": _stat(d),
            "b_better": int((d > 0).sum()),
            "b_worse": int((d < 0).sum()),
            "equal": int((d == 0).sum()),
        }
    return out
