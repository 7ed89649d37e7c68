"""Which processed recordings a command works on: the ``WORK/<recording_id>/`` folders that
``aria2mano process`` made (each holds ``source.json`` and one folder per stage), and a job's
share of them."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TypeVar

from aria2mano.errors import InputError

T = TypeVar("T")


def find_work_folders(paths: Iterable[Path]) -> list[Path]:
    """Each path that is a processed recording's folder (it holds ``source.json``), and the
    recording folders inside each other path (a WORK folder), sorted and without repeats.
    ``InputError`` naming the first path when there is none."""
    paths = list(paths)
    found = set()
    for path in paths:
        own = path / "source.json"
        found |= {own.parent} if own.exists() else {p.parent for p in path.glob("*/source.json")}
    if not found:
        first = paths[0] if paths else "."
        raise InputError(f"{first}: no processed recordings (WORK/<id>/source.json) found")
    return sorted(found)


def in_shard(items: Sequence[T], shard: tuple[int, int]) -> list[T]:
    """Job i of n's share of ``items``, ``shard = (i, n)``: those at positions k with k % n == i
    in sorted order, so that n jobs over the same items take each exactly once."""
    index, count = shard
    return [item for k, item in enumerate(sorted(items)) if k % count == index]  # type: ignore[type-var]
