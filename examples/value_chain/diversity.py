"""How diverse K samples of one scene are: a ``hug bench -k K`` results folder -> per object,
the spread of approach directions and the fraction of distinct successful grasps.

    python examples/value_chain/diversity.py RUN/results/model_test_k16 --bench RUN/world/bench

For each (object, view) the K predicted grasps (``predicted.grasps.npz``, world frame) are
compared: the approach direction is the palm normal (the canonical hand's ``palm_axes`` x axis,
turned by the wrist rotation); its spread is the mean angle to the mean direction. Two
successful grasps are the same grasp when their wrists are within ``SAME_M`` and their
rotations within ``SAME_DEG``; distinct successes are counted greedily. Writes DIVERSITY.json
and prints a table (mean ± SE over the views).
"""

from __future__ import annotations

import json
from pathlib import Path

import click
import numpy as np

SAME_M = 0.02
SAME_DEG = 30.0


def _angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip((np.trace(a @ b.T) - 1) / 2, -1, 1))))


def distinct(positions: np.ndarray, rotations: np.ndarray) -> int:
    """Greedy count of grasps no two of which are within SAME_M and SAME_DEG of each other."""
    kept: list[int] = []
    for k in range(len(positions)):
        if all(
            np.linalg.norm(positions[k] - positions[j]) > SAME_M
            or _angle_deg(rotations[k], rotations[j]) > SAME_DEG
            for j in kept
        ):
            kept.append(k)
    return len(kept)


def diversity(results_dir: Path, bench: Path) -> dict:
    with np.load(results_dir / "predicted.grasps.npz") as z:
        pos, rot = z["wrist_position"].astype(float), z["wrist_rotation"].astype(float)
        objects, views = z["object_id"].astype(str), z["view_id"].astype(str)
    with np.load(bench / "hand.npz") as z:
        palm_normal = np.asarray(z["palm_axes"], float)[:, 0]
    success = {
        r["grasp"]: r["success"] for r in json.loads((results_dir / "results.json").read_text())["grasps"]
    }
    rows = []
    for key in sorted(set(zip(objects, views, strict=True))):
        idx = np.flatnonzero((objects == key[0]) & (views == key[1]))
        approach = rot[idx] @ palm_normal
        mean = approach.mean(0) / max(np.linalg.norm(approach.mean(0)), 1e-9)
        spread = float(np.degrees(np.arccos(np.clip(approach @ mean, -1, 1))).mean())
        ok = [i for i in idx if success.get(int(i), False)]
        rows.append(
            {
                "object": key[0],
                "view": key[1],
                "samples": len(idx),
                "approach_spread_deg": spread,
                "successes": len(ok),
                "distinct_successes": distinct(pos[ok], rot[ok]) if ok else 0,
            }
        )
    return {"same_m": SAME_M, "same_deg": SAME_DEG, "views": rows}


def _mean_se(values: list[float]) -> str:
    v = np.asarray(values, float)
    se = v.std(ddof=1) / np.sqrt(len(v)) if len(v) > 1 else 0.0
    return f"{v.mean():.1f} ± {se:.1f}"


@click.command(context_settings={"help_option_names": ["-h", "--help"]})
@click.argument("results_dir", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--bench", type=click.Path(exists=True, file_okay=False, path_type=Path), required=True)
def main(results_dir: Path, bench: Path) -> None:
    doc = diversity(results_dir, bench)
    (results_dir / "DIVERSITY.json").write_text(json.dumps(doc, indent=2) + "\n")
    rows = doc["views"]
    k = rows[0]["samples"] if rows else 0
    fraction = [100 * r["distinct_successes"] / r["samples"] for r in rows]
    click.echo(
        f"{len(rows)} views, K = {k}: approach spread {_mean_se([r['approach_spread_deg'] for r in rows])} "
        f"deg; distinct successful grasps {_mean_se(fraction)} % of K"
    )


if __name__ == "__main__":
    main()
