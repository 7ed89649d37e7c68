"""``aria2mesh build`` and ``aria2mesh render``: scene directories -> simulation assets, and
pictures of them."""

from __future__ import annotations

from pathlib import Path

import click

from aria2mesh.cli_errors import OutputPath, reports_input_errors
from aria2mesh.errors import InputError


@click.command("build")
@click.argument("scene_dirs", nargs=-1, required=True, type=click.Path(path_type=Path))
@click.option(
    "-o",
    "--output",
    type=OutputPath(folder=True),
    default=Path("assets"),
    show_default=True,
    help="Assets folder: OUTPUT/<scene>/scene.xml, scene.json and objects/<name>/ per scene.",
)
@click.option("--workers", type=click.IntRange(1), default=1, show_default=True, help="Processes.")
@click.option("--shard", default=None, metavar="i/n", help="Build only objects with index % n == i.")
@click.option("--no-sim-check", is_flag=True, help="Skip the drop-on-table check in MuJoCo.")
@click.option(
    "--strict",
    is_flag=True,
    help="An implausible object (size outside 5 mm .. 2 m or far outside its size label, density "
    "outside 20-5000 kg/m³: wrong units or labels) fails instead of building with a warning.",
)
@click.option(
    "--repair",
    type=click.Choice(["never", "auto", "always"]),
    default="never",
    show_default=True,
    help="Alpha-wrap meshes into watertight solids: never (only objects whose scene.json says "
    '"repair": true), auto (also those that fail the mesh checks, e.g. non-manifold; each is named '
    "and meta.json records why) or always.",
)
@reports_input_errors
def build(
    *,
    scene_dirs: tuple[Path, ...],
    output: Path,
    workers: int,
    shard: str | None,
    no_sim_check: bool,
    strict: bool,
    repair: str,
) -> None:
    """Build assets for every object of the given scene directories (or folders of them).

    Objects that fail report why and do not stop the others; unchanged objects are skipped.
    Implausible sizes and densities are warned about (meta.json "warnings"). Exit code 1 when
    any object failed.
    """
    from aria2mesh.assets.build import BuildParams
    from aria2mesh.assets.runner import build_scenes, find_scene_dirs, parse_shard

    params = BuildParams(sim_check=not no_sim_check, strict=strict, repair=repair)
    results = build_scenes(
        find_scene_dirs(list(scene_dirs)), output, params, workers=workers, shard=parse_shard(shard)
    )
    for ms in results.values():
        for m in ms:
            for warning in m.get("warnings", []):
                click.echo(f"warning: {warning}", err=True)
            if m.get("repaired") and not m.get("cached"):
                click.echo(f"repaired {m['name']} by alpha wrapping ({m['repaired']})", err=True)
    failed = [(s, m) for s, ms in results.items() for m in ms if "error" in m]
    done = sum(len(ms) for ms in results.values()) - len(failed)
    for _, m in failed:
        click.echo(f"error: {m['error']}", err=True)
    click.echo(f"built {done} objects into {output}" + (f", {len(failed)} failed" if failed else ""))
    if failed:
        raise SystemExit(1)


@click.command("render")
@click.argument("scene_xml", type=click.Path(path_type=Path))
@click.option("-o", "--output", type=OutputPath(folder=True), required=True, help="Folder for the views.")
@click.option(
    "--views", "count", type=click.IntRange(1), default=6, show_default=True, help="Cameras on a ring."
)
@click.option(
    "--size", default="640x480", show_default=True, metavar="WxH", help="Image width x height, pixels."
)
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
    *, scene_xml: Path, output: Path, count: int, size: str, distance: float, elevation: float, target: str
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
    cams = ring_cameras(count, width, height, distance=distance, elevation_deg=elevation, target=aim)
    doc = render_views(scene_xml, cams, output, width, height)
    click.echo(f"wrote {len(doc['views'])} views of {len(doc['objects'])} objects to {output}")
