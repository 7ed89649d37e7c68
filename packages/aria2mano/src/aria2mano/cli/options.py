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
