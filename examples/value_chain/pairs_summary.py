"""The synthetic-pairs recipe's table (``pairs.sh``): every method scored the same way on val and
test, per sample (K = 10) and as the executed grasp (best of 16, ranked and verified on the
observed object), with the grasp metrics of the per-sample run.

    python examples/value_chain/pairs_summary.py OUT      writes OUT/summary.md and OUT/summary.json
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
from pathlib import Path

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
    methods = ["heuristic", *[m for m in methods if m != "heuristic"]]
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
    tail = ["", "Wall time per step (s):", "", "```", timings.rstrip(), "```", ""]
    (out / "summary.md").write_text("\n".join(head + lines + tail))
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    print("\n".join(head + lines))


if __name__ == "__main__":
    main(Path(sys.argv[1]))
