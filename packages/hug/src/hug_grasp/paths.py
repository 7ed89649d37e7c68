"""Paths that a file names stay inside that file's folder.

The same module ships in each of the three packages (they share no code); a test keeps the
three copies identical.
"""

from __future__ import annotations

import os
from pathlib import Path

from hug_grasp.errors import InputError


def contained(root: str | os.PathLike[str], relative: object, where: str) -> Path:
    """``root / relative`` for a path read from a file (``where``: that file and field, for errors).

    Raises ``InputError`` when ``relative`` is not a relative path string, or when the path
    leaves ``root`` once resolved: through ``..``, or through a symlink pointing out of it. A
    path that does not exist yet is checked the same way (its existing parents resolved)."""
    if not isinstance(relative, str) or not relative:
        raise InputError(f"{where}: expected a relative path, got {relative!r}")
    if Path(relative).is_absolute():
        raise InputError(f"{where}: {relative!r} is absolute, expected a path inside {root}")
    base = Path(root).resolve()
    path = Path(root) / relative
    if not path.resolve().is_relative_to(base):
        raise InputError(f"{where}: {relative!r} leaves {root}, expected a path inside it")
    return path
