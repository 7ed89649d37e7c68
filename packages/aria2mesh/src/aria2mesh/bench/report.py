"""Benchmark results on disk: results.json, report.md (the paper's table layout) and plots."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from aria2mesh.io.atomic import atomic_path

CATEGORIES = ("cylindrical", "spheroidal", "prismatic", "appendaged", "amorphous")
SIZES = ("small", "medium", "large")


def _fmt(stat: dict, scale: float = 1.0, digits: int = 1) -> str:
    if stat["mean"] is None:
        return "–"
    return f"{stat['mean'] * scale:.{digits}f} ± {stat['se'] * scale:.{digits}f}"


def _row(label: str, agg: dict) -> str:
    return (
        f"| {label} | {agg['grasps']} | {_fmt(agg['success_rate_pct'])} | "
        f"{_fmt(agg['strict_success_rate_pct'])} | {agg['objects_with_success']}/"
        f"{agg['objects']} | {_fmt(agg['contact_error_m'], 1000)} | {_fmt(agg['intersection_pct'])} | "
        f"{_fmt(agg['penetration_depth_m'], 1000)} | {_fmt(agg['miss_distance_m'], 1000)} | "
        f"{_fmt(agg['penetration_volume_pct'], 1.0, 2)} |"
    )


def markdown(title: str, groups: dict, stages: dict[str, int]) -> str:
    head = (
        "| group | grasps | SR % | strict SR % | objects ≥ 1 success | contact err mm | intersection % | "
        "pen. depth mm | miss dist mm | pen. volume % |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    )
    lines = [
        f"# {title}",
        "",
        "Mean ± standard error over grasps. Lengths in mm. SR: the paper's protocol (what its tables "
        "compare with); strict SR also fails a grasp whose hand penetrates the object deeper than "
        "the protocol's `max_penetration_m` at the grasp pose (stage `deep_penetration`).",
        "",
        head,
        _row("**all**", groups["all"]),
    ]
    for key in ("split", "category", "size"):
        for value, agg in groups[key].items():
            lines.append(_row(f"{key}: {value}", agg))
    lines += [
        "",
        "## Failure stages",
        "",
        "| stage | grasps |",
        "|---|---:|",
        *[f"| {k} | {v} |" for k, v in sorted(stages.items())],
        "",
        "## Per object",
        "",
        head,
    ]
    lines += [_row(name, agg) for name, agg in groups["object"].items()]
    return "\n".join(lines) + "\n"


def plot_sr(groups: dict, path: Path) -> None:
    """Success rate by category and by size, with standard-error bars."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), dpi=110)
    for ax, key, order in ((axes[0], "category", CATEGORIES), (axes[1], "size", SIZES)):
        labels = [k for k in order if k in groups[key]]
        means = [groups[key][k]["success_rate_pct"]["mean"] for k in labels]
        errs = [groups[key][k]["success_rate_pct"]["se"] for k in labels]
        ax.bar(labels, means, yerr=errs, capsize=4, color="#4c72b0")
        ax.set_ylim(0, 105)
        ax.set_ylabel("success rate %")
        ax.set_title(f"SR by {key}")
        ax.tick_params(axis="x", rotation=20)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)


def plot_offset(deltas_cm: list[float], by_size: dict[str, list[dict]], path: Path) -> None:
    fig, ax = plt.subplots(figsize=(5.5, 3.8), dpi=110)
    for size in SIZES:
        if size not in by_size:
            continue
        means = [a["success_rate_pct"]["mean"] for a in by_size[size]]
        errs = [a["success_rate_pct"]["se"] for a in by_size[size]]
        ax.errorbar(deltas_cm, means, yerr=errs, marker="o", capsize=3, label=size)
    ax.set_xlabel("wrist offset δ per axis (cm)")
    ax.set_ylabel("success rate %")
    ax.set_ylim(0, 105)
    ax.legend(title="size")
    ax.set_title("Oracle grasps shifted along all three wrist axes")
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
