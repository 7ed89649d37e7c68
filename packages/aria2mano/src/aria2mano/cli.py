"""The ``aria2mano`` command line: a thin layer over the library functions."""

from __future__ import annotations

import functools
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click
import numpy as np

from aria2mano import __version__
from aria2mano.errors import InputError


class CliError(click.ClickException):
    """Printed as one line, ``error: <file or field>: <what was expected>``, exit code 2."""

    exit_code = 2

    def show(self, file=None) -> None:
        click.echo(f"error: {self.format_message()}", err=True, file=file)


def reports_input_errors(fn: Callable[..., Any]) -> Callable[..., Any]:
    """Turn library InputErrors into a one-line message and exit code 2."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return fn(*args, **kwargs)
        except InputError as exc:
            raise CliError(str(exc)) from None

    return wrapper


def parse_beta(text: str | None) -> np.ndarray | None:
    """'0.1,0,-0.5,...' (10 numbers) -> (10,) array; None keeps the model's default."""
    if text is None:
        return None
    try:
        values = [float(v) for v in text.replace(" ", "").split(",") if v != ""]
    except ValueError:
        raise InputError(f"--beta: expected 10 comma-separated numbers, got {text!r}") from None
    if len(values) != 10:
        raise InputError(f"--beta: expected 10 values, got {len(values)}")
    beta = np.array(values)
    if not np.all(np.isfinite(beta)):
        raise InputError("--beta: contains NaN or infinite values")
    return beta


@click.group(
    context_settings={"help_option_names": ["-h", "--help"]},
    epilog="Run 'aria2mano COMMAND --help' for the options of each command.",
)
@click.version_option(__version__, prog_name="aria2mano")
def main() -> None:
    """Egocentric Aria recordings -> a dataset of MANO hand grasps.

    \b
    validate  check extracted recordings against the recording format
    hand      the MANO hand model: export the canonical hand file, draw posed hands
    """


@main.command("validate")
@click.argument("recordings", nargs=-1, required=True, type=click.Path(path_type=Path))
def validate(recordings: tuple[Path, ...]) -> None:
    """Check extracted recording folders (docs/formats.md §4): layout, calibrations, frames,
    trajectory and hand-tracking CSVs. Prints one line per recording; exit code 2 if any fails."""
    from aria2mano.io.recording import read_recording

    failed = 0
    for path in recordings:
        try:
            rec = read_recording(path)
        except InputError as exc:
            click.echo(f"FAIL {path}: {exc}", err=True)
            failed += 1
            continue
        frames = ", ".join(f"{s.label} {len(s.files)}" for s in rec.cameras.values())
        click.echo(f"ok   {path}: {rec.id} ({rec.device}; {frames})")
    if failed:
        raise CliError(f"{failed} of {len(recordings)} recordings failed validation")


@main.group()
def hand() -> None:
    """The MANO hand model (official pickle via --mano-dir/$MANO_DIR, or the open surrogate)."""


_mano_dir = click.option(
    "--mano-dir",
    type=click.Path(path_type=Path),
    default=None,
    help="Folder with the licensed MANO_RIGHT.pkl / MANO_LEFT.pkl (default: $MANO_DIR, "
    "else the open surrogate hand shipped with aria2mano).",
)
_side = click.option("--side", type=click.Choice(["right", "left"]), default="right", show_default=True)
_beta = click.option(
    "--beta",
    default=None,
    metavar="B0,...,B9",
    help="The 10 shape coefficients (default: zeros; the paper's subject beta is not published).",
)


@hand.command("export")
@_mano_dir
@_side
@_beta
@click.option("-o", "--output", type=click.Path(path_type=Path), required=True, help="hand.npz to write.")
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
@_mano_dir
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
@click.option("-o", "--output", type=click.Path(path_type=Path), required=True, help="PNG to write.")
@reports_input_errors
def hand_show(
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
    render_poses(load_side=side, mano_dir=mano_dir, betas=betas, names=named, pose_file=pose_file,
                 output=output)  # fmt: skip
    click.echo(f"wrote {output}")
