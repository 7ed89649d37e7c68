"""``aria2mesh objects``: scene directories from a procedural library or an existing object set."""

from __future__ import annotations

from pathlib import Path

import click

from aria2mesh.cli_errors import OutputPath, reports_input_errors
from aria2mesh.errors import InputError


@click.group()
def objects() -> None:
    """Make scene directories that 'aria2mesh build' consumes."""


@objects.command("synth")
@click.option("-o", "--output", type=OutputPath(folder=True), required=True, help="Folder for the scenes.")
@click.option(
    "--seed",
    type=click.IntRange(0),
    default=0,
    show_default=True,
    help="Seed of the random shapes and stretches (the same seed gives the same library).",
)
@click.option(
    "--per-cell",
    type=click.IntRange(1),
    default=2,
    show_default=True,
    help="Objects per category x size cell (5 x 3 cells).",
)
@click.option(
    "--per-scene",
    type=click.IntRange(1),
    default=5,
    show_default=True,
    help="Objects per scene directory (the last one may hold fewer).",
)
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
    *,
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
    objs = library(
        per_cell,
        seed,
        limit=limit,
        avoid=avoided,
        min_chamfer_m=min_chamfer_mm / 1000,
        prefix=prefix,
        stretch=stretch,
    )
    rows = [(o.name, o.category, o.size, o.mass_g, o.mesh) for o in objs]
    dirs = write_scenes(rows, output, per_scene)
    click.echo(f"wrote {len(objs)} objects in {len(dirs)} scene directories under {output}")
    if avoided:
        nearest = min(o.nearest_avoided_m for o in objs if o.nearest_avoided_m is not None)
        click.echo(f"nearest avoided object (of {len(avoided)}): {nearest * 1000:.2f} mm Chamfer")


@objects.command("import")
@click.argument("source")
@click.option("-o", "--output", type=OutputPath(folder=True), required=True, help="Folder for the scenes.")
@click.option(
    "--per-scene",
    type=click.IntRange(1),
    default=5,
    show_default=True,
    help="Objects per scene directory (the last one may hold fewer).",
)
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
