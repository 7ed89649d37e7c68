"""The ``aria2mesh`` command line: a thin layer over the library functions."""

from __future__ import annotations

from pathlib import Path

import click

from aria2mesh import __version__
from aria2mesh.errors import InputError


class CliError(click.ClickException):
    """Printed as one line, ``error: <file or field>: <what was expected>``, exit code 2."""

    exit_code = 2

    def show(self, file=None) -> None:
        click.echo(f"error: {self.format_message()}", err=True, file=file)


@click.group(
    context_settings={"help_option_names": ["-h", "--help"]},
    epilog="Run 'aria2mesh COMMAND --help' for the options of each command.",
)
@click.version_option(__version__, prog_name="aria2mesh")
def main() -> None:
    """Object scans and meshes -> simulation assets, the MANO simulation hand and HUG-Bench.

    \b
    hand      the simulation hand built from a canonical-hand file (hand.npz)
    """


@main.group()
def hand() -> None:
    """The MANO simulation hand, built from aria2mano's canonical-hand file."""


@hand.command("info")
@click.argument("hand_file", type=click.Path(path_type=Path))
def hand_info(hand_file: Path) -> None:
    """Check a canonical-hand file (format, version, shapes, checksum) and describe it."""
    from aria2mesh.io.canonical_hand import describe, load_canonical_hand

    try:
        click.echo(describe(load_canonical_hand(hand_file)))
    except InputError as exc:
        raise CliError(str(exc)) from None
