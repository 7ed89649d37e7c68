"""The synthetic-pairs recipe's table (``pairs.sh``): every method scored the same way on val and
test, per sample (K = 10) and as the executed grasp (best of 16, ranked and verified on the
observed object), with the grasp metrics of the per-sample run.

    python examples/value_chain/pairs_summary.py OUT      writes OUT/summary.md and OUT/summary.json
"""

from __future__ import annotations

import hashlib
import json
import re
import subprocess
import sys
from pathlib import Path

SUBSET = re.compile(r"_(\d+)obj$")  # a run trained on the nested subset of n objects
METRICS = (
    ("success_rate_pct", "SR %", 1.0),
    ("strict_success_rate_pct", "strict SR %", 1.0),
    ("contact_error_m", "contact err mm", 1000.0),
    ("miss_distance_m", "miss mm", 1000.0),
)


def _cell(table: dict, key: str, scale: float) -> str:
    m = table.get(key) or {}
    if m.get("mean") is None:
        return "–"
    return f"{m['mean'] * scale:.1f} ± {(m.get('se') or 0) * scale:.1f}"


def _all(folder: Path) -> dict | None:
    path = folder / "results.json"
    return json.loads(path.read_text())["aggregates"]["all"] if path.exists() else None


def main(out: Path) -> None:
    results = out / "results"
    methods = sorted({p.name.rsplit("_k10_", 1)[0] for p in results.glob("*_k10_*")})
    scaled = [m for m in methods if SUBSET.search(m)]  # the data-scaling runs, reported apart
    methods = ["heuristic", *[m for m in methods if m != "heuristic" and m not in scaled]]
    summary: dict = {}
    lines = [
        "| method | split | per sample: SR % | strict SR % | contact err mm | miss mm "
        "| executed (verified best of 16): SR % | strict SR % |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for split in ("val", "test"):
        oracle = _all(out / "world" / "oracle")
        for method in methods:
            per = _all(results / f"{method}_k10_{split}")
            exe = _all(results / f"{method}_verified_{split}")
            if per is None:
                continue
            summary[f"{method}/{split}"] = {"per_sample": per, "executed": exe}
            cells = [_cell(per, k, s) for k, _, s in METRICS]
            exe_cells = [_cell(exe or {}, k, 1.0) for k in ("success_rate_pct", "strict_success_rate_pct")]
            lines.append(f"| {method} | {split} | " + " | ".join(cells + exe_cells) + " |")
    if oracle is not None:
        lines.append(
            f"| oracle grasps (the bench's own, all splits) | all | {_cell(oracle, 'success_rate_pct', 1)} "
            f"| {_cell(oracle, 'strict_success_rate_pct', 1)} | – | – | – | – |"
        )
    pairs = json.loads((out / "pairs" / "dataset.json").read_text())
    bench = out / "world" / "bench" / "bench.json"
    git = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    commit = git.stdout.strip()
    timings = (out / "timings.tsv").read_text() if (out / "timings.tsv").exists() else ""
    head = [
        f"# Synthetic-pairs recipe: {out}",
        "",
        f"commit {commit}; bench.json sha256 {hashlib.sha256(bench.read_bytes()).hexdigest()[:16]}; "
        f"pairs: {pairs['counts']['entries']} entries, {pairs['counts']['objects']} objects, "
        f"{pairs['counts']['grasps']} distinct grasps (index.csv sha256 "
        f"{hashlib.sha256((out / 'pairs' / 'index.csv').read_bytes()).hexdigest()[:16]})",
        "",
    ]
    scaling, summary["scaling"] = scaling_table(out, pairs, scaled)
    tail = ["", "Wall time per step (s):", "", "```", timings.rstrip(), "```", ""]
    (out / "summary.md").write_text("\n".join(head + lines + scaling + tail))
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    print("\n".join(head + lines + scaling))


def scaling_table(out: Path, pairs: dict, scaled: list[str]) -> tuple[list[str], list[dict]]:
    """The data-scaling figure (the paper's Fig. 5 layout): per-sample SR against the distinct
    training grasps of each nested subset, for each config trained on every subset (its run on
    all of the pairs is ``<config>_k10_*``), one table per config; also ``OUT/scaling.png``, one
    series per config and split, the heuristic as a line."""
    if not scaled:
        return [], []
    subsets = {s["name"]: s for s in pairs["subsets"]}
    lines, rows = [], []
    for config in sorted({SUBSET.sub("", m) for m in scaled}):
        runs = sorted((m for m in scaled if SUBSET.sub("", m) == config), key=_objects)
        table = []
        for name in [*runs, config]:
            subset = subsets["all" if name == config else SUBSET.search(name).group(0)[1:]]
            row = {"config": config, "run": name, "objects": subset.get("objects")}
            row["grasps"] = subset.get("grasps")
            for split in ("val", "test"):
                row[split] = (_all(out / "results" / f"{name}_k10_{split}") or {}).get("success_rate_pct")
            table.append(row)
        lines += [
            "",
            f"Data scaling ({config}, per sample, K = 10):",
            "",
            "| run | objects | distinct grasps | SR % val | SR % test |",
            "|---|---:|---:|---:|---:|",
        ]
        lines += [
            f"| {r['run']} | {r['objects']} | {r['grasps']} | {_cell({'m': r['val']}, 'm', 1)} "
            f"| {_cell({'m': r['test']}, 'm', 1)} |"
            for r in table
        ]
        rows += table
    heuristic = {split: _all(out / "results" / f"heuristic_k10_{split}") for split in ("val", "test")}
    _plot(out / "scaling.png", rows, heuristic)
    return [*lines, "", "![data scaling](scaling.png)"], rows


def _objects(run: str) -> int:
    return int(SUBSET.search(run).group(1))


def _plot(path: Path, rows: list[dict], heuristic: dict) -> None:
    import matplotlib
    import matplotlib.ticker

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4.2), dpi=120)
    markers = "osD^v"
    for c, config in enumerate(dict.fromkeys(r["config"] for r in rows)):
        mine = [r for r in rows if r["config"] == config]
        for split, style in (("val", ":"), ("test", "-")):
            points = [(r["grasps"], r[split]) for r in mine if r[split] and r["grasps"]]
            if points:
                x = [g for g, _ in points]
                y = [m["mean"] for _, m in points]
                se = [m.get("se") or 0 for _, m in points]
                ax.errorbar(
                    x, y, yerr=se, marker=markers[c % len(markers)], ls=style, capsize=3,
                    color=f"C{c}", label=f"{config}, {split}",
                )  # fmt: skip
    for split, style in (("val", ":"), ("test", "--")):
        h = (heuristic.get(split) or {}).get("success_rate_pct", {}).get("mean")
        if h is not None:
            ax.axhline(h, ls=style, color="gray", alpha=0.7, label=f"heuristic, {split}")
    ax.set_xscale("log")
    ax.set_xticks(sorted({r["grasps"] for r in rows if r["grasps"]}))  # the subsets' own counts
    ax.xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
    ax.xaxis.set_minor_locator(matplotlib.ticker.NullLocator())
    ax.set_xlabel("distinct training grasps (object, grasp)")
    ax.set_ylabel("SR per sample, K = 10 (%)")
    ax.set_title("Data scaling on synthetic pairs (nested subsets)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


if __name__ == "__main__":
    main(Path(sys.argv[1]))
