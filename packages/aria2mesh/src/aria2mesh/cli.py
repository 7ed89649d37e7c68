"""The ``aria2mesh`` command line: a thin layer over the library functions."""

from __future__ import annotations

from pathlib import Path

import click

from aria2mesh import __version__
from aria2mesh.cli_errors import OneLineGroup, OutputPath, reports_input_errors
from aria2mesh.errors import InputError


class RenamedOption(click.Option):
    """An option whose last name is its old spelling: accepted, but left out of ``--help``
    (kept for one release; the CHANGELOG says so)."""

    def get_help_record(self, ctx: click.Context) -> tuple[str, str] | None:
        shown, self.opts = self.opts, self.opts[:-1]
        try:
            return super().get_help_record(ctx)
        finally:
            self.opts = shown


@click.group(
    cls=OneLineGroup,
    context_settings={"help_option_names": ["-h", "--help"]},
    epilog="Run 'aria2mesh COMMAND --help' for the options of each command.",
)
@click.version_option(__version__, prog_name="aria2mesh")
def main() -> None:
    """Object scans and meshes -> simulation assets, the MANO simulation hand and HUG-Bench.

    \b
    objects   make scene directories: a procedural object library, or import existing objects
    build     scene directories -> watertight, decomposed MJCF/URDF assets and scene.xml
    hand      the simulation hand built from a canonical-hand file (hand.npz)
    render    RGB, depth and object masks of a built scene from given cameras
    bench     HUG-Bench: build a benchmark, evaluate or score grasps, the oracle, the offset study
    """


@main.group()
def objects() -> None:
    """Make scene directories that 'aria2mesh build' consumes."""


@objects.command("synth")
@click.option("-o", "--output", type=OutputPath(folder=True), required=True, help="Folder for the scenes.")
@click.option("--seed", type=click.IntRange(0), default=0, show_default=True)
@click.option(
    "--per-cell",
    type=click.IntRange(1),
    default=2,
    show_default=True,
    help="Objects per category x size cell (5 x 3 cells).",
)
@click.option("--per-scene", type=click.IntRange(1), default=5, show_default=True)
@click.option(
    "--limit",
    type=click.IntRange(1),
    default=None,
    help="At most this many objects, spread over the categories first (for small test libraries).",
)
@click.option(
    "--avoid",
    multiple=True,
    type=click.Path(exists=True, file_okay=False, path_type=Path),
    help="Scene directories (or folders of them) whose objects this library must not repeat, "
    "e.g. a benchmark's objects when making training objects. Repeatable.",
)
@click.option(
    "--min-chamfer-mm",
    type=click.FloatRange(0),
    default=2.0,
    show_default=True,
    help="With --avoid: an object closer than this (symmetric Chamfer, best heading) to an avoided "
    "one is drawn again. The same shape measures about 0.3 mm.",
)
@click.option(
    "--stretch",
    type=click.FloatRange(0, 0.5),
    default=0.0,
    show_default=True,
    help="Scale each shape by random factors in [1 - s, 1 + s] per axis: other proportions than "
    "the default library's.",
)
@click.option("--prefix", default="", help="Start every object name with this (e.g. train_).")
@reports_input_errors
def objects_synth(
    output: Path,
    seed: int,
    per_cell: int,
    per_scene: int,
    limit: int | None,
    avoid: tuple[Path, ...],
    min_chamfer_mm: float,
    stretch: float,
    prefix: str,
) -> None:
    """A procedural library of everyday-like objects in 5 categories x 3 sizes."""
    from aria2mesh.objects.synth import library, scene_surfaces
    from aria2mesh.objects.write import write_scenes

    if prefix and not prefix.replace("_", "").replace("-", "").isalnum():
        raise InputError(f"--prefix: expected letters, digits, '_' or '-', got {prefix!r}")
    avoided = list(scene_surfaces(list(avoid)).values()) if avoid else []
    objs = library(per_cell, seed, limit, avoided, min_chamfer_mm / 1000, prefix, stretch)
    rows = [(o.name, o.category, o.size, o.mass_g, o.mesh) for o in objs]
    dirs = write_scenes(rows, output, per_scene)
    click.echo(f"wrote {len(objs)} objects in {len(dirs)} scene directories under {output}")
    if avoided:
        nearest = min(o.nearest_avoided_m for o in objs)
        click.echo(f"nearest avoided object (of {len(avoided)}): {nearest * 1000:.2f} mm Chamfer")


@objects.command("import")
@click.argument("source")
@click.option("-o", "--output", type=OutputPath(folder=True), required=True, help="Folder for the scenes.")
@click.option("--per-scene", type=click.IntRange(1), default=5, show_default=True)
@reports_input_errors
def objects_import(source: str, output: Path, per_scene: int) -> None:
    """Turn existing MJCF/URDF/mesh objects into scene directories.

    SOURCE is a collection folder, one MJCF/URDF/mesh file, or the name of an installed Python
    package holding objects (e.g. envpool_assets_mujoco_large). Each MJCF model file is one
    object, read by MuJoCo (meshdir, scale, .msh, poses); each URDF one object; a folder of
    MJCF fragments one object; loose meshes one object each where no description exists.
    Meshes are referenced in place, or written under OUTPUT/merged when transformed or merged.
    Unreadable objects are skipped with their reason; implausible sizes are warned about.
    """
    from aria2mesh.objects.importer import import_collection, resolve_source, write_import_scenes

    result = import_collection(resolve_source(source), output)
    dirs = write_import_scenes(result.objects, output, per_scene)
    for o in result.objects:
        click.echo(f"  {o.name}: {o.category}, {o.size}, {o.mass_g:.0f} g")
    for line in result.skipped:
        click.echo(f"skipped: {line}", err=True)
    for line in result.warnings:
        click.echo(f"warning: {line}", err=True)
    click.echo(
        f"imported {len(result.objects)} objects ({len(result.skipped)} skipped); "
        f"wrote {len(dirs)} scene directories under {output}"
    )


@main.command("build")
@click.argument("scene_dirs", nargs=-1, required=True, type=click.Path(path_type=Path))
@click.option("-o", "--output", type=OutputPath(folder=True), default=Path("assets"), show_default=True)
@click.option("--workers", type=click.IntRange(1), default=1, show_default=True, help="Processes.")
@click.option("--shard", default=None, metavar="i/n", help="Build only objects with index % n == i.")
@click.option("--no-sim-check", is_flag=True, help="Skip the drop-on-table check in MuJoCo.")
@click.option(
    "--strict",
    is_flag=True,
    help="An implausible object (size outside 5 mm .. 2 m or far outside its size label, density "
    "outside 20-5000 kg/m³: wrong units or labels) fails instead of building with a warning.",
)
@reports_input_errors
def build(
    scene_dirs: tuple[Path, ...],
    output: Path,
    workers: int,
    shard: str | None,
    no_sim_check: bool,
    strict: bool,
) -> None:
    """Build assets for every object of the given scene directories (or folders of them).

    Objects that fail report why and do not stop the others; unchanged objects are skipped.
    Implausible sizes and densities are warned about (meta.json "warnings"). Exit code 1 when
    any object failed.
    """
    from aria2mesh.assets.build import BuildParams
    from aria2mesh.assets.runner import build_scenes, find_scene_dirs, parse_shard

    params = BuildParams(sim_check=not no_sim_check, strict=strict)
    results = build_scenes(find_scene_dirs(list(scene_dirs)), output, params, workers, parse_shard(shard))
    for ms in results.values():
        for m in ms:
            for warning in m.get("warnings", []):
                click.echo(f"warning: {warning}", err=True)
    failed = [(s, m) for s, ms in results.items() for m in ms if "error" in m]
    done = sum(len(ms) for ms in results.values()) - len(failed)
    for _, m in failed:
        click.echo(f"error: {m['error']}", err=True)
    click.echo(f"built {done} objects into {output}" + (f", {len(failed)} failed" if failed else ""))
    if failed:
        raise SystemExit(1)


@main.command("render")
@click.argument("scene_xml", type=click.Path(path_type=Path))
@click.option("-o", "--output", type=OutputPath(folder=True), required=True, help="Folder for the views.")
@click.option(
    "--views", "count", type=click.IntRange(1), default=6, show_default=True, help="Cameras on a ring."
)
@click.option("--size", default="640x480", show_default=True, metavar="WxH")
@click.option(
    "--distance",
    type=click.FloatRange(0.05, 20.0),
    default=0.7,
    show_default=True,
    help="Metres from the target.",
)
@click.option(
    "--elevation",
    type=click.FloatRange(-90.0, 90.0),
    default=40.0,
    show_default=True,
    help="Degrees above the table.",
)
@click.option(
    "--target", default="0,0,0.05", show_default=True, metavar="X,Y,Z", help="World point looked at."
)
@reports_input_errors
def render(
    scene_xml: Path, output: Path, count: int, size: str, distance: float, elevation: float, target: str
) -> None:
    """Render RGB, depth (uint16 mm) and object masks of a built scene from a ring of cameras."""
    import numpy as np

    from aria2mesh.sim.views import render_views, ring_cameras

    try:
        width, height = (int(v) for v in size.lower().split("x"))
        aim = np.array([float(v) for v in target.split(",")])
    except ValueError:
        raise InputError(f"--size/--target: expected WxH and X,Y,Z, got {size!r}, {target!r}") from None
    if not scene_xml.is_file():
        raise InputError(f"{scene_xml}: scene file not found")
    cams = ring_cameras(count, width, height, distance, elevation, aim)
    doc = render_views(scene_xml, cams, output, width, height)
    click.echo(f"wrote {len(doc['views'])} views of {len(doc['objects'])} objects to {output}")


@main.group()
def bench() -> None:
    """HUG-Bench: build a benchmark, evaluate grasps with the paper's protocol, reports."""


@bench.command("build")
@click.argument("assets", nargs=-1, required=True, type=click.Path(path_type=Path))
@click.option(
    "--mano",
    "--hand",
    "hand_file",
    cls=RenamedOption,
    type=click.Path(path_type=Path),
    required=True,
    help="The canonical MANO hand (hand.npz from 'aria2mano hand export').",
)
@click.option("-o", "--output", type=OutputPath(folder=True), required=True, help="Benchmark folder.")
@click.option("--split-seed", type=click.IntRange(0), default=0, show_default=True)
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
@click.option("--workers", type=click.IntRange(1), default=1, show_default=True)
@reports_input_errors
def bench_build(
    assets: tuple[Path, ...],
    hand_file: Path,
    output: Path,
    split_seed: int,
    views: int,
    human: Path | None,
    workers: int,
) -> None:
    """Build a benchmark from built scenes (ASSETS: 'aria2mesh build' output folders)."""
    from aria2mesh.bench.benchmark import build_bench
    from aria2mesh.io.grasps import read_grasps

    doc = build_bench(
        list(assets),
        hand_file,
        output,
        split_seed,
        views,
        workers=workers,
        human_grasps=read_grasps(human) if human else None,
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
@click.option("--bench", "bench_dir", type=click.Path(path_type=Path), required=True)
@click.option("--grasps", "grasps_file", type=click.Path(path_type=Path), required=True)
@click.option("--split", type=click.Choice(["val", "test", "all"]), default="all", show_default=True)
@click.option("--workers", type=click.IntRange(1), default=1, show_default=True)
@click.option("-o", "--output", type=OutputPath(folder=True), required=True)
@reports_input_errors
def bench_eval(bench_dir: Path, grasps_file: Path, split: str, workers: int, output: Path) -> None:
    """Evaluate a grasps file: results.json, report.md and SR plots."""
    from aria2mesh.bench.evaluate import evaluate
    from aria2mesh.io.grasps import read_grasps

    _report(evaluate(bench_dir, read_grasps(grasps_file), grasps_file, output, split, workers), output)


@bench.command("score")
@click.option("--bench", "bench_dir", type=click.Path(path_type=Path), required=True)
@click.option(
    "--records",
    "records_file",
    type=click.Path(path_type=Path),
    required=True,
    help="Per-grasp outcomes simulated elsewhere (hug.grasp_records, e.g. from 'hug sim').",
)
@click.option("-o", "--output", type=OutputPath(folder=True), required=True)
@reports_input_errors
def bench_score(bench_dir: Path, records_file: Path, output: Path) -> None:
    """Score grasps simulated elsewhere: the same results.json, report.md and plots as eval."""
    from aria2mesh.bench.evaluate import score_records

    _report(score_records(bench_dir, records_file, output), output)


@bench.command("oracle")
@click.option("--bench", "bench_dir", type=click.Path(path_type=Path), required=True)
@click.option("--split", type=click.Choice(["val", "test", "all"]), default="all", show_default=True)
@click.option("--workers", type=click.IntRange(1), default=1, show_default=True)
@click.option("-o", "--output", type=OutputPath(folder=True), required=True)
@reports_input_errors
def bench_oracle(bench_dir: Path, split: str, workers: int, output: Path) -> None:
    """Replay the benchmark's oracle grasps through the protocol."""
    from aria2mesh.bench.benchmark import read_bench
    from aria2mesh.bench.evaluate import evaluate
    from aria2mesh.io.grasps import read_grasps

    path = bench_dir / read_bench(bench_dir)["oracle"]["file"]
    _report(
        evaluate(bench_dir, read_grasps(path), path, output, split, workers, title="Oracle grasps"), output
    )


@bench.command("offset-study")
@click.option("--bench", "bench_dir", type=click.Path(path_type=Path), required=True)
@click.option("--deltas", default="0,1,2,3,4,5,6", show_default=True, help="Offsets per axis, cm.")
@click.option("--workers", type=click.IntRange(1), default=1, show_default=True)
@click.option("-o", "--output", type=OutputPath(folder=True), required=True)
@reports_input_errors
def bench_offset(bench_dir: Path, deltas: str, workers: int, output: Path) -> None:
    """Shift every oracle grasp by delta along all three wrist axes; plot SR against delta by size."""
    from aria2mesh.bench.evaluate import offset_study

    try:
        values = [float(v) for v in deltas.split(",")]
    except ValueError:
        raise InputError(f"--deltas: expected comma-separated numbers, got {deltas!r}") from None
    study = offset_study(bench_dir, output, values, workers)
    for d, agg in zip(values, study["all"], strict=True):
        click.echo(f"delta {d:g} cm: SR {agg['success_rate_pct']['mean']:.1f} %")


@main.group()
def hand() -> None:
    """The MANO simulation hand, built from aria2mano's canonical-hand file."""


@hand.command("bake")
@click.argument("hand_file", type=click.Path(path_type=Path))
@click.option("-o", "--output", type=OutputPath(folder=True), required=True, help="Folder for the hand.")
@reports_input_errors
def hand_bake(hand_file: Path, output: Path) -> None:
    """Bake the position-actuated MANO capsule hand (right and mirrored left) for MuJoCo."""
    from aria2mesh.io.canonical_hand import load_canonical_hand
    from aria2mesh.sim.hand import bake_hand

    doc = bake_hand(load_canonical_hand(hand_file), output)
    click.echo(f"wrote {output}/hand.json and {', '.join(s['model'] for s in doc['sides'].values())}")


@hand.command("info")
@click.argument("hand_file", type=click.Path(path_type=Path))
@reports_input_errors
def hand_info(hand_file: Path) -> None:
    """Check a canonical-hand file (format, version, shapes, checksum) and describe it."""
    from aria2mesh.io.canonical_hand import describe, load_canonical_hand

    click.echo(describe(load_canonical_hand(hand_file)))
