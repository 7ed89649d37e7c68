"""Options and parsers shared by several ``aria2mano`` commands."""

from __future__ import annotations

from pathlib import Path

import click
import numpy as np

from aria2mano.cli_errors import CliError
from aria2mano.errors import InputError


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


mano_dir_option = click.option(
    "--mano-dir",
    type=click.Path(path_type=Path),
    default=None,
    help="Folder with the licensed MANO_RIGHT.pkl / MANO_LEFT.pkl (default: $MANO_DIR, "
    "else the open surrogate hand shipped with aria2mano).",
)


def hand_options(command):
    """``--mano-dir`` and ``--beta``: the MANO model and the shape of the canonical hand a
    command builds (:func:`canonical_hand`); review, export and grasps must use process's."""
    beta = click.option(
        "--beta",
        default=None,
        metavar="B0,...,B9",
        help="The canonical hand's 10 shape values, comma-separated (default: zeros); review, "
        "export and grasps must be given process's.",
    )
    return mano_dir_option(beta(command))


def hand_betas(beta: str | None) -> tuple[float, ...]:
    """``--beta`` as the 10 shape values of the canonical hand (zeros when not given)."""
    betas = parse_beta(beta)
    return tuple(float(b) for b in (np.zeros(10) if betas is None else betas))


def canonical_hand(mano_dir: Path | None, beta: str | None):
    """The right canonical hand of ``--mano-dir`` (or the surrogate) at ``--beta``'s shape."""
    from aria2mano.hand.canonical import make_canonical_hand
    from aria2mano.hand.model_file import load_mano

    return make_canonical_hand(load_mano("right", mano_dir), np.array(hand_betas(beta)))


def parse_shard(text: str | None) -> tuple[int, int]:
    if text is None:
        return 0, 1
    try:
        i, n = (int(x) for x in text.split("/"))
    except ValueError:
        raise CliError(f"--shard: expected i/n, got {text!r}") from None
    if not 0 <= i < n:
        raise CliError(f"--shard: expected 0 <= i < n, got {text!r}")
    return i, n
