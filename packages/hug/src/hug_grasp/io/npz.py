"""npz files with a JSON header (docs/formats.md §0): written atomically, read without pickles."""

from __future__ import annotations

import json
import os
import zipfile
from pathlib import Path

import numpy as np

from hug_grasp.errors import InputError
from hug_grasp.io.atomic import atomic_path


def write_npz(path: str | os.PathLike[str], header: dict, arrays: dict[str, np.ndarray]) -> Path:
    """``arrays`` plus ``header`` as a 0-d unicode JSON entry, uncompressed, under a temporary
    name renamed into place."""
    with atomic_path(Path(path)) as tmp, open(tmp, "wb") as f:
        np.savez(f, header=np.array(json.dumps(header)), **{k: np.asarray(v) for k, v in arrays.items()})
    return Path(path)


def read_npz(path: str | os.PathLike[str], expected: str) -> tuple[dict | None, dict[str, np.ndarray]]:
    """(header or None when absent, the other arrays); a file that does not load is an
    ``InputError`` saying it should be ``expected``."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
        header = json.loads(str(data.pop("header"))) if "header" in data else None
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise InputError(f"{path}: expected {expected} ({exc})") from None
    if header is not None and not isinstance(header, dict):
        raise InputError(f"{path}: expected {expected} (its 'header' entry is not a JSON object)")
    return header, data


def check_format(path: str | os.PathLike[str], header: dict | None, name: str, version: int) -> dict:
    """The header, when it names format ``name`` at ``version``; otherwise a one-line error."""
    header = header or {}
    if header.get("format") != name or header.get("version") != version:
        raise InputError(
            f"{path}: expected {name} version {version}, got {header.get('format')!r} "
            f"version {header.get('version')!r}"
        )
    return header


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
