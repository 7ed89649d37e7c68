"""``aria2mano hand``: the canonical hand file and pictures of posed hands."""

from __future__ import annotations

from pathlib import Path

import click
import numpy as np

from aria2mano.cli.options import mano_dir_option, parse_beta
from aria2mano.cli_errors import OutputPath, reports_input_errors


@click.group()
def hand() -> None:
    """The MANO hand model (official pickle via --mano-dir/$MANO_DIR, or the open surrogate)."""


_side = click.option(
    "--side",
    type=click.Choice(["right", "left"]),
    default="right",
    show_default=True,
    help="Which hand: the right or the left MANO model (official or surrogate).",
)
_beta = click.option(
    "--beta",
    default=None,
    metavar="B0,...,B9",
    help="The 10 shape coefficients (default: zeros; the paper's subject beta is not published).",
)


@hand.command("export")
@mano_dir_option
@_side
@_beta
@click.option("-o", "--output", type=OutputPath(folder=False), required=True, help="hand.npz to write.")
@reports_input_errors
def hand_export(mano_dir: Path | None, side: str, beta: str | None, output: Path) -> None:
    """Write the canonical-hand file (format hug.canonical_hand) for one fixed shape."""
    from aria2mano.hand.canonical import make_canonical_hand, save_canonical_hand
    from aria2mano.hand.model_file import load_mano

    model = load_mano(side, mano_dir)  # type: ignore[arg-type]
    betas = parse_beta(beta)
    canonical = make_canonical_hand(model, np.zeros(10) if betas is None else betas)
    save_canonical_hand(canonical, output)
    click.echo(f"wrote {output} ({model.source} {side} hand, checksum {canonical.checksum[:12]})")


@hand.command("show")
@mano_dir_option
@_side
@_beta
@click.option(
    "--pose",
    "poses",
    multiple=True,
    type=click.Choice(["flat", "fist", "pinch"]),
    help="Named pose; repeat for several panels (default: flat, fist and pinch).",
)
@click.option(
    "--pose-file",
    type=click.Path(path_type=Path),
    default=None,
    help=".npy with 15x3 finger axis-angles or 15x3x3 rotations (MANO joints 1..15).",
)
@click.option("-o", "--output", type=OutputPath(folder=False), required=True, help="PNG to write.")
@reports_input_errors
def hand_show(
    *,
    mano_dir: Path | None,
    side: str,
    beta: str | None,
    poses: tuple[str, ...],
    pose_file: Path | None,
    output: Path,
) -> None:
    """Draw the posed hand mesh with its skeleton and 21 landmarks to a PNG."""
    from aria2mano.hand.show import render_poses

    betas = parse_beta(beta)
    named = list(poses) if poses or pose_file else ["flat", "fist", "pinch"]
    render_poses(
        load_side=side, mano_dir=mano_dir, betas=betas, names=named, pose_file=pose_file, output=output
    )
    click.echo(f"wrote {output}")
