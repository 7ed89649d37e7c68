"""The ``hug`` command line: a thin layer over the library functions."""

from __future__ import annotations

from pathlib import Path

import click

from hug import __version__
from hug.errors import InputError


class CliError(click.ClickException):
    """Printed as one line, ``error: <file or field>: <what was expected>``, exit code 2."""

    exit_code = 2

    def show(self, file=None) -> None:
        click.echo(f"error: {self.format_message()}", err=True, file=file)


@click.group(
    context_settings={"help_option_names": ["-h", "--help"]},
    epilog="Run 'hug COMMAND --help' for the options of each command.",
)
@click.version_option(__version__, prog_name="hug")
def main() -> None:
    """Human Universal Grasping: predict natural human grasps and execute them on robot hands.

    \b
    hand-info   check and describe a canonical-hand file (hand.npz from aria2mano)
    """


@main.command("hand-info")
@click.argument("hand_file", type=click.Path(path_type=Path))
def hand_info(hand_file: Path) -> None:
    """Check a canonical-hand file (format, version, shapes, checksum) and describe it."""
    from hug.io.canonical_hand import describe, load_canonical_hand

    try:
        click.echo(describe(load_canonical_hand(hand_file)))
    except InputError as exc:
        raise CliError(str(exc)) from None
