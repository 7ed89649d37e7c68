"""``aria2mesh bench``: build HUG-Bench, evaluate or score grasps on it, the oracle and the offset study."""

from __future__ import annotations

import math
from pathlib import Path

import click

from aria2mesh.cli_errors import OutputPath, reports_input_errors
from aria2mesh.errors import InputError


@click.group()
def bench() -> None:
    """HUG-Bench: build a benchmark, evaluate grasps with the paper's protocol, reports."""


@bench.command("build")
@click.argument("assets", nargs=-1, required=True, type=click.Path(path_type=Path))
@click.option(
    "--mano",
    "hand_file",
    type=click.Path(path_type=Path),
    required=True,
    help="The canonical MANO hand (hand.npz from 'aria2mano hand export').",
)
@click.option("-o", "--output", type=OutputPath(folder=True), required=True, help="Benchmark folder.")
@click.option(
    "--split-seed",
    type=click.IntRange(0),
    default=0,
    show_default=True,
    help="Seed of the val/test split (about 2/3 of each category x size cell to val) and of the "
    "oracle synthesiser.",
)
@click.option(
    "--views", type=click.IntRange(1), default=2, show_default=True, help="Rendered views per scene."
)
@click.option(
    "--grasps",
    "human",
    type=click.Path(path_type=Path),
    default=None,
    help="Recorded human grasps (world frame, object ids) to use instead of the oracle synthesiser.",
)
@click.option(
    "--oracle-count",
    type=click.IntRange(1),
    default=10,
    show_default=True,
    help="Physics-verified oracle grasps kept per object (spread over positions and orientations).",
)
@click.option(
    "--workers",
    type=click.IntRange(1),
    default=1,
    show_default=True,
    help="Processes for the oracle synthesis (not used with --grasps).",
)
@click.option(
    "--copy-assets",
    is_flag=True,
    help="Copy the built scenes into OUTPUT/assets/ and record the objects' assets relative to the "
    "benchmark, so that the folder can be moved or published whole (default: absolute paths).",
)
@reports_input_errors
def bench_build(
    *,
    assets: tuple[Path, ...],
    hand_file: Path,
    output: Path,
    split_seed: int,
    views: int,
    human: Path | None,
    oracle_count: int,
    workers: int,
    copy_assets: bool,
) -> None:
    """Build a benchmark from built scenes (ASSETS: 'aria2mesh build' output folders)."""
    from aria2mesh.bench.benchmark import build_bench
    from aria2mesh.io.grasps import read_grasps

    doc = build_bench(
        list(assets),
        hand_file,
        output,
        split_seed=split_seed,
        views_per_scene=views,
        oracle_count=oracle_count,
        workers=workers,
        human_grasps=read_grasps(human) if human else None,
        copy_assets=copy_assets,
    )
    click.echo(
        f"wrote {output}/bench.json: {len(doc['objects'])} objects, {len(doc['views'])} views, "
        f"{doc['oracle']['grasps']} oracle grasps"
    )


def _report(result: dict, output: Path) -> None:
    agg = result["aggregates"].get("all")
    if agg:
        sr = agg["success_rate_pct"]
        click.echo(
            f"SR {sr['mean']:.1f} ± {sr['se']:.1f} % over {agg['grasps']} grasps, "
            f"{agg['objects_with_success']}/{agg['objects']} objects with a success -> {output}"
        )


@bench.command("eval")
@click.option(
    "--bench",
    "bench_dir",
    type=click.Path(path_type=Path),
    required=True,
    help="A HUG-Bench folder from 'aria2mesh bench build'.",
)
@click.option(
    "--grasps",
    "grasps_file",
    type=click.Path(path_type=Path),
    required=True,
    help="The grasps to evaluate: a hug.grasps file (world frame, or camera frame with T_world_camera) "
    "with one of the benchmark's object ids per grasp.",
)
@click.option(
    "--split",
    type=click.Choice(["val", "test", "all"]),
    default="all",
    show_default=True,
    help="Evaluate only the grasps of the benchmark's objects in this split.",
)
@click.option(
    "--workers",
    type=click.IntRange(1),
    default=1,
    show_default=True,
    help="Processes over the objects; the results do not depend on their number.",
)
@click.option(
    "-o",
    "--output",
    type=OutputPath(folder=True, beside=("grasps_file",)),
    required=True,
    help="Results folder; it may be the folder that holds --grasps.",
)
@reports_input_errors
def bench_eval(bench_dir: Path, grasps_file: Path, split: str, workers: int, output: Path) -> None:
    """Evaluate a grasps file: results.json, report.md and SR plots."""
    from aria2mesh.bench.evaluate import evaluate
    from aria2mesh.io.grasps import read_grasps

    _report(
        evaluate(bench_dir, read_grasps(grasps_file), grasps_file, output, split=split, workers=workers),
        output,
    )


@bench.command("score")
@click.option(
    "--bench",
    "bench_dir",
    type=click.Path(path_type=Path),
    required=True,
    help="A HUG-Bench folder from 'aria2mesh bench build'.",
)
@click.option(
    "--records",
    "records_file",
    type=click.Path(path_type=Path),
    required=True,
    help="Per-grasp outcomes simulated elsewhere (hug.grasp_records, e.g. from 'hug sim').",
)
@click.option(
    "-o",
    "--output",
    type=OutputPath(folder=True, beside=("records_file",)),
    required=True,
    help="Results folder; it may be the folder that holds --records.",
)
@reports_input_errors
def bench_score(bench_dir: Path, records_file: Path, output: Path) -> None:
    """Score grasps simulated elsewhere: the same results.json, report.md and plots as eval."""
    from aria2mesh.bench.evaluate import score_records

    _report(score_records(bench_dir, records_file, output), output)


@bench.command("oracle")
@click.option(
    "--bench",
    "bench_dir",
    type=click.Path(path_type=Path),
    required=True,
    help="A HUG-Bench folder from 'aria2mesh bench build'.",
)
@click.option(
    "--split",
    type=click.Choice(["val", "test", "all"]),
    default="all",
    show_default=True,
    help="Evaluate only the grasps of the benchmark's objects in this split.",
)
@click.option(
    "--workers",
    type=click.IntRange(1),
    default=1,
    show_default=True,
    help="Processes over the objects; the results do not depend on their number.",
)
@click.option(
    "-o",
    "--output",
    type=OutputPath(folder=True),
    required=True,
    help="Results folder: results.json, report.md and the SR plot.",
)
@reports_input_errors
def bench_oracle(bench_dir: Path, split: str, workers: int, output: Path) -> None:
    """Replay the benchmark's oracle grasps through the protocol."""
    from aria2mesh.bench.benchmark import read_bench
    from aria2mesh.bench.evaluate import evaluate
    from aria2mesh.io.grasps import read_grasps

    path = bench_dir / read_bench(bench_dir)["oracle"]["file"]
    _report(
        evaluate(
            bench_dir, read_grasps(path), path, output, split=split, workers=workers, title="Oracle grasps"
        ),
        output,
    )


@bench.command("offset-study")
@click.option(
    "--bench",
    "bench_dir",
    type=click.Path(path_type=Path),
    required=True,
    help="A HUG-Bench folder from 'aria2mesh bench build'.",
)
@click.option("--deltas", default="0,1,2,3,4,5,6", show_default=True, help="Offsets per axis, cm.")
@click.option(
    "--workers",
    type=click.IntRange(1),
    default=1,
    show_default=True,
    help="Processes over the objects; the results do not depend on their number.",
)
@click.option(
    "-o",
    "--output",
    type=OutputPath(folder=True),
    required=True,
    help="Results folder: offset_study.json, offset_study.png and each delta's results in delta_<d>cm/.",
)
@reports_input_errors
def bench_offset(bench_dir: Path, deltas: str, workers: int, output: Path) -> None:
    """Shift every oracle grasp by delta along all three wrist axes; plot SR against delta by size."""
    from aria2mesh.bench.evaluate import offset_study

    try:
        values = [float(v) for v in deltas.split(",")]
    except ValueError:
        raise InputError(f"--deltas: expected comma-separated numbers, got {deltas!r}") from None
    if not all(math.isfinite(v) and abs(v) <= 50 for v in values) or len(set(values)) != len(values):
        raise InputError(f"--deltas: expected distinct finite offsets within ±50 cm, got {deltas!r}")
    study = offset_study(bench_dir, output, values, workers)
    for d, agg in zip(values, study["all"], strict=True):
        click.echo(f"delta {d:g} cm: SR {agg['success_rate_pct']['mean']:.1f} %")


@bench.command("pairs")
@click.option(
    "--bench",
    "bench_dir",
    type=click.Path(path_type=Path),
    required=True,
    help="A benchmark of training objects (a training world's grasps/ folder), never one that is scored on.",
)
@click.option(
    "-o", "--output", type=OutputPath(folder=True), required=True, help="Dataset folder (hug.dataset)."
)
@click.option(
    "--views", type=click.IntRange(1), default=16, show_default=True, help="Rendered views per scene."
)
@click.option(
    "--subsets",
    default="",
    help="Nested subsets besides 'all', as object counts, comma-separated: subset '<n>obj' holds the "
    "entries of the first n objects in rank order (hug train --subset).",
)
@click.option("--seed", type=click.IntRange(0), default=0, show_default=True, help="Cameras and order.")
@click.option(
    "--workers",
    type=click.IntRange(1),
    default=1,
    show_default=True,
    help="Processes rendering the scenes.",
)
@reports_input_errors
def bench_pairs(*, bench_dir: Path, output: Path, views: int, subsets: str, seed: int, workers: int) -> None:
    """Synthetic training pairs: render each scene from VIEWS cameras drawn around it and pair every
    object seen with each of its oracle grasps, written as a hug.dataset that 'hug train' reads
    (source "synthetic"; docs/formats.md §6)."""
    from aria2mesh.bench.pairs import PairParams, write_pairs

    try:
        sizes = tuple(int(s) for s in subsets.split(",") if s.strip())
    except ValueError:
        raise InputError(f"--subsets: expected comma-separated object counts, got {subsets!r}") from None
    if any(s <= 0 for s in sizes):
        raise InputError(f"--subsets: sizes must be positive, got {subsets!r}")
    doc = write_pairs(bench_dir, output, PairParams(views=views, seed=seed), subsets=sizes, workers=workers)
    c = doc["counts"]
    click.echo(
        f"wrote {output}/dataset.json: {c['entries']} entries, {c['objects']} objects, {c['grasps']} "
        f"distinct grasps, {doc['synthetic']['views_rendered']} views"
    )
