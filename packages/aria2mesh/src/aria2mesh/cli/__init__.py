"""The ``aria2mesh`` command line: one module per command group, each command a few lines over a
library function, every input error reported by one decorator (``cli_errors``)."""

from __future__ import annotations

import click

from aria2mesh import __version__
from aria2mesh.cli.assets import build, render
from aria2mesh.cli.bench import bench
from aria2mesh.cli.hand import hand
from aria2mesh.cli.objects import objects
from aria2mesh.cli_errors import OneLineGroup

__all__ = ["main"]


@click.group(
    cls=OneLineGroup,
    context_settings={"help_option_names": ["-h", "--help"]},
    epilog="Run 'aria2mesh COMMAND --help' for the options of each command.",
)
@click.version_option(__version__, prog_name="aria2mesh")
def main() -> None:
    """Object scans and meshes -> simulation assets, the MANO simulation hand and HUG-Bench."""


# Each command with its line in the group's help, in the order listed there.
COMMANDS = [
    (objects, "make scene directories: a procedural object library, or import existing objects"),
    (build, "scene directories -> watertight, decomposed MJCF/URDF assets and scene.xml"),
    (hand, "the simulation hand built from a canonical-hand file (hand.npz)"),
    (render, "RGB, depth and object masks of a built scene from given cameras"),
    (bench, "HUG-Bench: build a benchmark, evaluate or score grasps, the oracle, the offset study"),
]
for command, summary in COMMANDS:
    command.short_help = summary
    main.add_command(command)
