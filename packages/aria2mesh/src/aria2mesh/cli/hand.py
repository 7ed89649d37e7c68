"""``aria2mesh hand``: the simulation hand baked from a canonical-hand file, and what a hand file holds."""

from __future__ import annotations

from pathlib import Path

import click

from aria2mesh.cli_errors import OutputPath, reports_input_errors


@click.group()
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
