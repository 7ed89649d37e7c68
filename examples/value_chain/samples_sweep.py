"""How the executed grasp's SR grows with the samples drawn: a ``hug bench -k K --keep K
--verify`` results folder -> SR of the first grasp by each policy, for every k ≤ K.

    python examples/value_chain/samples_sweep.py RUN/model_val_k64 [RUN/heuristic_val_k64 ...] \
        --ks 4,8,16,32,64 --json SWEEP.json --plot sr_by_samples.png [--strict]

Such a folder holds, per (draw, view, object) pair, all K samples simulated twice: on the true
object (``results.json``, the rows in verified order) and on the view's estimate
(``verify/results/results.json``, the rows in rank order; ``hug bench --verify``). Drawing k of
the K samples at random keeps both orders among them, so each policy's choice with k samples
is known without simulating again:

- ranked: the best-ranked of the k (``hug bench --keep 1``);
- verified: of those that lift the estimate, the one least inside it (ties by rank), else
  the best-ranked (``hug bench --keep 1 --verify``, ``evaluation.bench.lifters_first``);
- any: the pair holds if any of the k does (what no policy exceeds).

SR is the mean over pairs of the chosen sample's success, each pair averaged over ``--subsets``
random k-subsets (k = K: the one set). ± SE over the pairs (draws of one view count as pairs of
their own here, so the SE is slightly optimistic next to ``hug bench --draws``' SE over views).
"""

from __future__ import annotations

import json
from pathlib import Path

import click
import numpy as np

from hug_grasp.evaluation.bench import lifters_first
from hug_grasp.evaluation.compare import read_results
from hug_grasp.io.grasps import read_grasps

POLICIES = ("ranked", "verified", "any")


def _column(records: list[dict], rows: int, key: str, dtype=bool) -> np.ndarray:
    """One field of the per-grasp records by grasp row (None, e.g. the depth of a hand not
    intersecting the object, reads as 0)."""
    column = np.zeros(rows, dtype)
    for r in records:
        column[r["grasp"]] = r.get(key) or 0
    return column


Estimate = tuple[np.ndarray, np.ndarray]  # (lifts, depth_m) of a pair's samples on its estimate


def pairs(folder: Path, strict: bool = False) -> list[tuple[np.ndarray, Estimate | None]]:
    """Per pair, the true success of its K samples in rank order and, on the view's estimate,
    whether each lifts it and how deep it starts inside it; None where the view gave no
    estimate (the pair's samples then stay in rank order). ``strict``: the true success by the
    strict SR (``strict_success``), the estimate's as the choice uses it."""
    main, records = read_results(folder)
    true = _column(records, len(main), "strict_success" if strict else "success")
    verify = read_grasps(folder / "verify" / "samples.grasps.npz")
    tried = json.loads((folder / "verify" / "results" / "results.json").read_text())["grasps"]
    lifted, depth_m = (
        _column(tried, len(verify), "success"),
        _column(tried, len(verify), "penetration_depth_m", float),
    )
    if main.score is None or verify.score is None:
        raise click.UsageError(f"{folder}: expected ranked samples (hug bench --keep K --verify)")
    view, obj = main.view_id, main.object_id
    starts = np.flatnonzero(np.r_[True, (view[1:] != view[:-1]) | (obj[1:] != obj[:-1])])
    K = int(np.diff(np.r_[starts, len(main)]).min())
    if len(main) % K or (len(verify) % K):
        raise click.UsageError(f"{folder}: expected blocks of K = {K} samples per pair")
    # The estimate blocks follow the pairs that got one, in pair order; each pair's rows are the
    # same samples in both files, in rank order there and in verified order here. Matched by
    # wrist position (scores may tie: the heuristic's); a pair without an estimate kept its
    # rank order.
    out, v = [], 0
    for b in range(len(main) // K):
        rows = np.arange(b * K, (b + 1) * K)
        est = None
        if v < len(verify) // K:
            block = np.arange(v * K, (v + 1) * K)
            seen = verify.wrist_position[block, None] - main.wrist_position[None, rows]
            gap = np.linalg.norm(seen, axis=-1)
            match = rows[gap.argmin(1)]
            if np.all(gap.min(1) < 1e-6) and len(set(match)) == K:
                rows, est, v = match, (lifted[block], depth_m[block]), v + 1
        out.append((true[rows], est))
    if v != len(verify) // K:
        raise click.UsageError(f"{folder}: {len(verify) // K - v} estimate blocks match no pair")
    return out


def _subset(est: Estimate | None, rows: np.ndarray) -> Estimate | None:
    return None if est is None else (est[0][rows], est[1][rows])


def choice(true: np.ndarray, est: Estimate | None, policy: str) -> bool:
    if policy == "any":
        return bool(true.any())
    if policy == "verified" and est is not None:
        return bool(true[lifters_first(*est)[0]])
    return bool(true[0])


def sweep(folder: Path, ks: list[int], subsets: int, seed: int = 0, strict: bool = False) -> dict:
    rng = np.random.default_rng(seed)
    data = pairs(folder, strict)
    K = len(data[0][0])
    table = {}
    for k in [k for k in ks if k <= K]:
        per_pair = {p: [] for p in POLICIES}
        for true, est in data:
            draws = (
                [np.arange(K)]
                if k == K
                else [np.sort(rng.choice(K, k, replace=False)) for _ in range(subsets)]
            )
            for p in POLICIES:
                per_pair[p].append(np.mean([choice(true[s], _subset(est, s), p) for s in draws]))
        table[k] = {
            p: {"mean": 100 * float(np.mean(v)), "se": 100 * float(np.std(v, ddof=1) / np.sqrt(len(v)))}
            for p, v in per_pair.items()
        }
    return {"folder": str(folder), "pairs": len(data), "K": K, "strict": strict, "sr_pct": table}


@click.command()
@click.argument(
    "folders", nargs=-1, required=True, type=click.Path(exists=True, file_okay=False, path_type=Path)
)
@click.option("--ks", default="4,8,16,32,64", show_default=True, help="Sample counts k to report (≤ K).")
@click.option("--subsets", default=20, show_default=True, help="Random k-subsets per pair (k < K).")
@click.option("--json", "json_out", type=click.Path(path_type=Path), default=None)
@click.option("--plot", type=click.Path(path_type=Path), default=None, help="SR against k (PNG).")
@click.option("--labels", default=None, help="Comma-separated names of the folders in the plot.")
@click.option("--strict", is_flag=True, help="Score the chosen samples by the strict SR.")
def main(
    folders: tuple[Path, ...],
    ks: str,
    subsets: int,
    json_out: Path | None,
    plot: Path | None,
    labels: str | None,
    strict: bool,
) -> None:
    """The executed grasp's SR against the samples drawn, per policy (module docstring)."""
    results = [sweep(f, [int(k) for k in ks.split(",")], subsets, strict=strict) for f in folders]
    for r in results:
        click.echo(f"{r['folder']} ({r['pairs']} pairs, K = {r['K']})")
        click.echo("| k | " + " | ".join(POLICIES) + " |")
        for k, row in r["sr_pct"].items():
            click.echo(
                f"| {k} | "
                + " | ".join(f"{row[p]['mean']:.1f} ± {row[p]['se']:.1f}" for p in POLICIES)
                + " |"
            )
    if json_out:
        json_out.write_text(json.dumps(results, indent=1))
    if plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        names = labels.split(",") if labels else [Path(r["folder"]).name for r in results]
        if len(names) != len(results):
            raise click.UsageError(f"--labels: expected {len(results)} names, got {len(names)}")
        fig, ax = plt.subplots(figsize=(6, 4))
        for r, name in zip(results, names, strict=True):
            ks_ = list(r["sr_pct"])
            for p, style in (("verified", "-o"), ("ranked", "--s")):
                ax.plot(
                    ks_,
                    [r["sr_pct"][k][p]["mean"] for k in ks_],
                    style,
                    label=f"{name}: {p}",
                )
        ax.set_xscale("log", base=2)
        ax.set_xlabel("samples drawn (k)")
        ax.set_ylabel("SR of the executed grasp, %")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(plot, dpi=120)


if __name__ == "__main__":
    main()
