"""The aria2mano dataset as hug reads it (``hug.dataset`` v1, docs/formats.md §6): the
document, a subset's keys and one entry's members decoded to arrays.

The one home of the format in hug. It sits in the data layer, below ``io/``, because the
training stream reads it and ``io.checkpoint`` stores the data's ``Normaliser``.
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import cast

import cv2
import numpy as np

from hug_grasp.errors import InputError
from hug_grasp.paths import contained

MEMBERS = ("json", "rgb.jpg", "gray.png", "depth.png", "mask.png")  # of one entry in a shard


@dataclass(frozen=True)
class Dataset:
    """An opened dataset: its folder and ``dataset.json``, read once and passed down."""

    root: Path
    doc: dict
    _subsets: dict[str, set[str]] = field(default_factory=dict, compare=False, repr=False)

    @property
    def shards(self) -> list[str]:
        where = f"{self.root / 'dataset.json'}: shards"
        return [
            str(contained(self.root, s.get("path"), f"{where}[{k}].path"))
            for k, s in enumerate(self.doc["shards"])
        ]

    @property
    def hand_file(self) -> Path:
        return contained(self.root, self.doc["hand"], f"{self.root / 'dataset.json'}: hand")

    @property
    def source(self) -> str:
        """Where its grasps come from: "recordings" (``aria2mano export``, the default when
        ``dataset.json`` names none) or "synthetic" (``aria2mesh bench pairs``)."""
        return str(self.doc.get("source", "recordings"))

    def subset_keys(self, name: str) -> set[str]:
        """The keys of subset ``name``: the entries whose ``rank`` in ``index.csv`` is below its size."""
        if name not in self._subsets:
            sizes = {s["name"]: s["size"] for s in self.doc["subsets"]}
            if name not in sizes:
                raise InputError(
                    f"{self.root / 'dataset.json'}: subset {name!r} is not one of {', '.join(sizes)}"
                )
            index = contained(self.root, self.doc["index"], f"{self.root / 'dataset.json'}: index")
            with open(index, newline="") as f:
                self._subsets[name] = {r["key"] for r in csv.DictReader(f) if int(r["rank"]) < sizes[name]}
        return self._subsets[name]


def open_dataset(root: str | Path) -> Dataset:
    """``ROOT/dataset.json``, checked to be ``hug.dataset`` version 1."""
    path = Path(root) / "dataset.json"
    try:
        doc = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise InputError(f"{path}: expected an aria2mano dataset ({exc})") from None
    if not isinstance(doc, dict):
        raise InputError(f"{path}: expected a hug.dataset JSON object, got {type(doc).__name__}")
    if doc.get("format") != "hug.dataset" or doc.get("version") != 1:
        raise InputError(
            f"{path}: expected hug.dataset version 1, got {doc.get('format')!r} {doc.get('version')!r}"
        )
    return Dataset(Path(root), doc)


def decode_entry(members: dict[str, bytes]) -> dict:
    """The raw members of one WebDataset entry (``json``, ``rgb.jpg``/``gray.png``,
    ``depth.png``, ``mask.png``) -> arrays and the record."""
    record = json.loads(members["json"])
    # cv2.imdecode's stub says "| None" (bytes it cannot decode): typed as decoded here.
    if "rgb.jpg" in members:
        image = cv2.cvtColor(
            cast(np.ndarray, cv2.imdecode(np.frombuffer(members["rgb.jpg"], np.uint8), cv2.IMREAD_COLOR)),
            cv2.COLOR_BGR2RGB,
        )
    else:
        gray = cast(
            np.ndarray, cv2.imdecode(np.frombuffer(members["gray.png"], np.uint8), cv2.IMREAD_GRAYSCALE)
        )
        image = np.repeat(gray[..., None], 3, -1)
    depth = (
        cast(
            np.ndarray, cv2.imdecode(np.frombuffer(members["depth.png"], np.uint8), cv2.IMREAD_UNCHANGED)
        ).astype(np.float32)
        / 1000.0
    )
    mask = (
        cast(np.ndarray, cv2.imdecode(np.frombuffer(members["mask.png"], np.uint8), cv2.IMREAD_UNCHANGED)) > 0
    )
    return {"record": record, "image": image, "depth": depth, "mask": mask}


SOURCES = ("recordings", "synthetic")


def require_sources(datasets: list[Dataset], sources: tuple[str, ...] | list[str]) -> None:
    """Check that every source in ``sources`` ("recordings", "synthetic") has a dataset among
    ``datasets``: an ``InputError`` naming the datasets and their sources otherwise (a recipe that
    needs human grasps given synthetic pairs only)."""
    have = {d.source for d in datasets}
    for source in sources:
        if source not in SOURCES:
            raise InputError(f"source {source!r}: expected one of {', '.join(SOURCES)}")
        if source not in have:
            given = ", ".join(f"{d.root} ({d.source})" for d in datasets)
            raise InputError(f"{given}: no dataset from {source} among them, and the run needs one")


def open_datasets(roots: list[str | Path] | tuple[str | Path, ...]) -> list[Dataset]:
    """Several datasets to train on together, checked to share one canonical hand (the grasp
    states of different hands cannot be mixed): an ``InputError`` naming the file otherwise."""
    datasets = [open_dataset(r) for r in roots]
    if not datasets:
        raise InputError("data: expected at least one dataset folder")
    first = datasets[0]
    for d in datasets[1:]:
        if d.doc.get("hand_checksum") != first.doc.get("hand_checksum"):
            raise InputError(
                f"{d.root / 'dataset.json'}: hand_checksum {d.doc.get('hand_checksum')!r} differs from "
                f"{first.root / 'dataset.json'}'s {first.doc.get('hand_checksum')!r} (one hand only)"
            )
    return datasets
