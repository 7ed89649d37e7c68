"""Atomic writes: write to a temporary name in the target folder, then rename into place.

The same module ships in each of the three packages (they share no code); a test keeps
the three copies identical. Results get the permissions a plain ``open()`` or ``mkdir()`` would
give them under the user's umask, not the 0600/0700 of ``tempfile``.
"""

from __future__ import annotations

import errno
import json
import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; on success rename it onto ``path``.

    On any exception the temporary file is removed and ``path`` is left untouched.
    """
    path = Path(path)
    if path.is_dir():  # else the rename fails naming the temporary, not the user's path
        raise IsADirectoryError(errno.EISDIR, "is a folder, expected a file name", str(path))
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.tmp-", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.chmod(tmp_path, 0o666 & ~_umask())
        os.replace(tmp_path, path)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()


@contextmanager
def atomic_dir(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield an empty temporary folder next to ``path``; on success it replaces ``path``.

    An existing ``path`` is moved aside first and put back if the swap fails; on any exception
    the temporary folder is removed and ``path`` is left as it was.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.tmp-", dir=path.parent))
    try:
        yield tmp
        os.chmod(tmp, 0o777 & ~_umask())
        if path.exists():
            old = path.with_name(f".{path.name}.old-{os.getpid()}")
            path.rename(old)
            try:
                tmp.rename(path)
            except BaseException:
                old.rename(path)
                raise
            shutil.rmtree(old)
        else:
            tmp.rename(path)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp)


def remove_temporaries(folder: str | os.PathLike[str], prefix: str = "") -> list[Path]:
    """Remove what a writer killed outright (kill -9, a power cut) left in ``folder``: the
    temporaries of ``atomic_path``/``atomic_dir`` for targets whose names start with ``prefix``.
    Call it only where no other process writes those targets at the same time."""
    removed = []
    for stale in Path(folder).glob(f".{prefix}*.tmp-*") if Path(folder).is_dir() else ():
        if stale.is_dir() and not stale.is_symlink():
            shutil.rmtree(stale)
        else:
            stale.unlink()
        removed.append(stale)
    return removed


def write_json(path: str | os.PathLike[str], doc: dict, sort_keys: bool = False) -> Path:
    """``doc`` as 2-space-indented JSON with a final newline, written atomically; ``sort_keys``
    orders the keys (the document's own order is kept by default)."""
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(doc, indent=2, sort_keys=sort_keys) + "\n")
    return Path(path)
