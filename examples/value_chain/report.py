"""The value chain's results in the paper's layout, from a run of ``run.sh``.

    python examples/value_chain/report.py runs/value_chain     # writes OUT/results.md and OUT/plots/

Tables (mean ± standard error over grasps; SR is the paper's protocol, strict SR also fails a
hand deeper than 1 cm in the object): SR by split for every method; SR by category and size on
the test split; the grasp metrics on the test split. Plots: SR by category and size, the
training loss, the validation SR over training steps. Also the commit, the dataset's
fingerprint and the wall time of each step.
"""

from __future__ import annotations

import csv
import hashlib
import json
import subprocess
from pathlib import Path

import click

CATEGORIES = ("cylindrical", "spheroidal", "prismatic", "appendaged", "amorphous")
SIZES = ("small", "medium", "large")
ABLATIONS = ("no_crop", "no_painting", "no_3d_loss", "points_only", "rgb_only")  # the paper's five
GROUPS = [("category", c) for c in CATEGORIES] + [("size", s) for s in SIZES]
# Method -> its results folder for a split (aria2mesh bench eval's results.json).
METHODS = {
    "true grasps of the recordings (oracle)": "results/oracle_true_{split}",
    "recovered by aria2mano (pipeline oracle)": "results/oracle_recovered_{split}",
    "heuristic": "results/heuristic_{split}",
    "model (best val checkpoint)": "results/model_{split}",
    "heuristic, the best of 16 by the ranking": "results/heuristic_keep1_{split}",
    "model, the best of 16 by the ranking (what hug execute runs)": "results/model_keep1_{split}",
    **{
        f"ablation: {a}{label}": f"results/{a}{suffix}_{{split}}"
        for a in ABLATIONS
        for label, suffix in (("", ""), (", the best of 16 by the ranking", "_keep1"))
    },
}
METRICS = [
    "| method | grasps | contact err mm | intersection % | pen. depth mm | pen. volume % | miss mm |",
    "|---|---:|---:|---:|---:|---:|---:|",
]


def _cell(stats: dict | None, key: str = "success_rate_pct", scale: float = 1.0, digits: int = 1) -> str:
    if not stats or key not in stats or stats[key].get("mean") is None:
        return "–"
    s = stats[key]
    return f"{s['mean'] * scale:.{digits}f} ± {(s.get('se') or 0) * scale:.{digits}f}"


def _aggregates(out: Path, method: str, split: str) -> dict:
    file = out / METHODS[method].format(split=split) / "results.json"
    return json.loads(file.read_text())["aggregates"] if file.exists() else {}


def _row(agg: dict, kind: str, name: str) -> dict | None:
    return agg.get(kind, {}).get(name)


def _present(out: Path) -> list[str]:
    """The methods that were run (an ablation may be left out)."""
    return [m for m in METHODS if any(_aggregates(out, m, split) for split in ("val", "test"))]


def _draw_notes(out: Path, methods: list[str]) -> list[str]:
    """A line per row that averages noise draws (``hug bench --draws``: OUT/.../draws.json)."""
    notes = []
    for name in methods:
        for split in ("val", "test"):
            file = out / METHODS[name].format(split=split) / "draws.json"
            if file.exists():
                d = json.loads(file.read_text())
                per_draw = ", ".join(f"{v:.1f}" for v in d["success_rate_pct_per_draw"])
                notes.append(
                    f"- {name}, {split}: the mean of {len(d['seeds'])} noise draws (seeds "
                    f"{', '.join(map(str, d['seeds']))}: {per_draw} %), "
                    f"± {d['success_rate_pct']['se_over_views']:.1f} over its {d['views']} views"
                )
    return ["", *notes] if notes else []


def build_report(out: Path) -> str:
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout
    index = out / "dataset" / "index.csv"  # every entry's key, recording and rank: the data's identity
    fingerprint = hashlib.sha256(index.read_bytes()).hexdigest() if index.exists() else "?"
    lines = ["# Value chain results", ""]
    lines += [
        f"Run `{out}`, commit `{commit.strip() or '?'}`, dataset (sha256 of index.csv) `{fingerprint[:16]}`.",
        "",
    ]
    lines += ["## SR by split (%, paper protocol and strict)", ""]
    lines += ["| method | val SR | val strict SR | test SR | test strict SR |", "|---|---:|---:|---:|---:|"]
    methods = _present(out)
    for name in methods:
        cells = []
        for split in ("val", "test"):
            row = _aggregates(out, name, split).get("all")
            cells += [_cell(row), _cell(row, "strict_success_rate_pct")]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines += _draw_notes(out, methods)
    lines += ["", "## Test split by category and size (SR %)", ""]
    lines += ["| method | " + " | ".join(g for _, g in GROUPS) + " |", "|---|" + "---:|" * len(GROUPS)]
    for name in methods:
        agg = _aggregates(out, name, "test")
        lines.append(f"| {name} | " + " | ".join(_cell(_row(agg, k, g)) for k, g in GROUPS) + " |")
    lines += ["", "## Test split: grasp metrics", "", *METRICS]
    for name in methods:
        row = _aggregates(out, name, "test").get("all")
        if row:
            lines.append(
                f"| {name} | {row['grasps']} | {_cell(row, 'contact_error_m', 1000)} | "
                f"{_cell(row, 'intersection_pct')} | {_cell(row, 'penetration_depth_m', 1000)} | "
                f"{_cell(row, 'penetration_volume_pct', digits=2)} | {_cell(row, 'miss_distance_m', 1000)} |"
            )
    timings = out / "timings.tsv"
    if timings.exists():
        lines += ["", "## Wall time (s, this machine)", "", "| step | s |", "|---|---:|"]
        with open(timings) as f:
            lines += [f"| {step} | {seconds} |" for step, seconds in csv.reader(f, delimiter="\t")]
    return "\n".join(lines) + "\n"


def _curve(rows: list[dict], y: str, path: Path, **labels) -> None:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(
        [int(r["step"]) for r in rows], [float(r[y]) for r in rows], "o-" if len(rows) < 50 else "-", lw=0.8
    )
    ax.set(xlabel="step", **labels)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plots(out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = out / "plots"
    folder.mkdir(exist_ok=True)
    made = []
    for csv_name, y, png, labels in (
        (
            "log.csv",
            "loss",
            "training_loss.png",
            {"ylabel": "loss", "yscale": "log", "title": "training loss"},
        ),
        (
            "bench.csv",
            "success_rate_pct",
            "val_sr.png",
            {"ylabel": "val SR %", "ylim": (0, 100), "title": "validation SR over training"},
        ),
    ):
        if (out / "run" / csv_name).exists():
            with open(out / "run" / csv_name) as f:
                _curve(list(csv.DictReader(f)), y, folder / png, **labels)
            made.append(folder / png)
    fig, ax = plt.subplots(figsize=(9, 3.8))
    methods = _present(out)
    width = 0.8 / max(len(methods), 1)
    for k, name in enumerate(methods):
        agg = _aggregates(out, name, "test")
        values = [
            ((_row(agg, kind, g) or {}).get("success_rate_pct") or {}).get("mean") or 0 for kind, g in GROUPS
        ]
        ax.bar([i + k * width for i in range(len(GROUPS))], values, width, label=name)
    ax.set_xticks([i + 0.4 - width / 2 for i in range(len(GROUPS))], [g for _, g in GROUPS], rotation=20)
    ax.set(ylabel="SR %", ylim=(0, 100), title="test split: SR by category and size")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(folder / "sr_by_category_size.png", dpi=120)
    plt.close(fig)
    return [*made, folder / "sr_by_category_size.png"]


@click.command(context_settings={"help_option_names": ["-h", "--help"]})
@click.argument("out", type=click.Path(exists=True, file_okay=False, path_type=Path))
def main(out: Path) -> None:
    """Write OUT/results.md and OUT/plots/ from a value-chain run folder."""
    (out / "results.md").write_text(build_report(out))
    made = plots(out)
    click.echo(f"wrote {out / 'results.md'} and {len(made)} plots in {out / 'plots'}")


if __name__ == "__main__":
    main()
