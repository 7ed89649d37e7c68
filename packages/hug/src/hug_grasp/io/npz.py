"""npz files with a JSON header (docs/formats.md §0), written atomically (``io/headers.py`` reads
them), and the checked float arrays of their rows."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from hug_grasp.errors import InputError
from hug_grasp.io.atomic import atomic_path


def write_npz(path: str | os.PathLike[str], header: dict, arrays: dict[str, np.ndarray]) -> Path:
    """``arrays`` plus ``header`` as a 0-d unicode JSON entry, uncompressed, under a temporary
    name renamed into place."""
    with atomic_path(Path(path)) as tmp, open(tmp, "wb") as f:
        # numpy's stub lets the ** arrays fill savez's allow_pickle (their keys are the arrays' names).
        np.savez(f, header=np.array(json.dumps(header)), **{k: np.asarray(v) for k, v in arrays.items()})  # pyright: ignore[reportArgumentType]
    return Path(path)


def finite_rows(
    path: str | os.PathLike[str], data: dict[str, np.ndarray], shapes: dict[str, tuple[int, ...]]
) -> tuple[dict[str, np.ndarray], int]:
    """The arrays ``shapes`` names, as float64, each of shape (N, *shape) with one N and finite;
    returns them and N. An ``InputError`` names the file and the array otherwise."""
    arrays, n = {}, None
    for name, shape in shapes.items():
        if name not in data:
            raise InputError(f"{path}: missing array {name}")
        a = data[name].astype(np.float64)
        n = len(a) if n is None else n
        if a.shape != (n, *shape):
            raise InputError(f"{path}: {name}: expected shape {(n, *shape)}, got {a.shape}")
        if not np.isfinite(a).all():
            raise InputError(f"{path}: {name}: not finite")
        arrays[name] = a
    return arrays, n or 0
