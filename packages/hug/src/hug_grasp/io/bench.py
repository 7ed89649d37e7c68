"""Reading a benchmark folder's ``bench.json`` (``hug.bench`` v1, docs/formats.md §9, written by
``aria2mesh bench build``)."""

from __future__ import annotations

import json
from pathlib import Path

from hug_grasp.errors import InputError
from hug_grasp.paths import contained


def read_bench(bench: Path) -> dict:
    path = Path(bench) / "bench.json"
    try:
        doc = json.loads(path.read_text())
    except FileNotFoundError:
        raise InputError(f"{path}: not found (build the benchmark with 'aria2mesh bench build')") from None
    except (OSError, json.JSONDecodeError) as exc:
        raise InputError(f"{path}: expected hug.bench version 1 ({exc})") from None
    if doc.get("format") != "hug.bench" or doc.get("version") != 1:
        raise InputError(f"{path}: expected hug.bench version 1")
    return doc


def object_asset(bench: Path, obj: dict) -> Path:
    """A ``bench.json`` object's asset folder: relative to the benchmark (``aria2mesh bench build
    --copy-assets``, checked to stay inside it) or absolute."""
    asset = obj.get("asset")
    if isinstance(asset, str) and Path(asset).is_absolute():
        return Path(asset)
    return contained(bench, asset, f"{Path(bench) / 'bench.json'}: objects[{obj.get('name')!r}].asset")
