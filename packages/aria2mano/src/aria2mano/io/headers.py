"""Reading files that carry a ``format``/``version`` header: JSON documents and npz archives
whose ``header`` entry holds the JSON header (docs/formats.md §0). Never unpickles. Kept
identical in the three packages (tests/test_shared_copies.py)."""

from __future__ import annotations

import json
import os
import zipfile
from pathlib import Path

import numpy as np

from aria2mano.errors import InputError


def check_header(header: dict, path: str | os.PathLike[str], fmt: str, version: int) -> dict:
    """``header`` when it names format ``fmt`` at ``version``; else an ``InputError`` naming
    ``path`` and what it holds instead."""
    if header.get("format") != fmt:
        raise InputError(f"{path}: format {header.get('format')!r}, expected {fmt!r}")
    if header.get("version") != version:
        raise InputError(f"{path}: {fmt} version {header.get('version')!r}, this reader knows {version}")
    return header


def read_json(path: Path, fmt: str, version: int, hint: str = "") -> dict:
    """A JSON document of the given format; ``hint`` says how to make one when it is missing."""
    try:
        doc = json.loads(path.read_text())
    except FileNotFoundError:
        raise InputError(f"{path}: not found" + (f" ({hint})" if hint else "")) from None
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}: invalid JSON ({exc})") from None
    if not isinstance(doc, dict):
        raise InputError(f"{path}: expected a JSON object with format {fmt}")
    return check_header(doc, path, fmt, version)


def read_npz_arrays(path: str | os.PathLike[str], expected: str) -> tuple[dict | None, dict[str, np.ndarray]]:
    """(the header, or None for an npz without one; the other arrays). A file that does not
    load, or whose header is not a JSON object, is an ``InputError`` saying it should be
    ``expected`` (e.g. "a hug.grasps npz")."""
    try:
        with np.load(path, allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in npz.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise InputError(f"{path}: not a readable {expected} ({exc})") from None
    if "header" not in arrays:
        return None, arrays
    try:
        header = json.loads(str(arrays.pop("header")))
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}: the 'header' entry is not JSON ({exc})") from None
    if not isinstance(header, dict):
        raise InputError(f"{path}: the 'header' entry is not a JSON object")
    return header, arrays


def read_npz(path: str | os.PathLike[str], fmt: str, version: int) -> tuple[dict, dict[str, np.ndarray]]:
    """(header, arrays) of an npz of format ``fmt`` at ``version``: its header is required."""
    header, arrays = read_npz_arrays(path, f"{fmt} npz")
    if header is None:
        raise InputError(f"{path}: missing 'header' entry (expected {fmt})")
    return check_header(header, path, fmt, version), arrays
