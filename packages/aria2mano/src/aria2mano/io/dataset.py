"""Writing the dataset's files (``hug.dataset`` v1, formats §6): tar shards of entries and the
index CSVs. What goes into an entry is decided in ``pipeline/entries.py``."""

from __future__ import annotations

import csv
import io
import json
import tarfile
from pathlib import Path

import cv2
import numpy as np

from aria2mano.io.atomic import atomic_path

INDEX_COLUMNS = (
    "key",
    "rank",
    "shard",
    "recording",
    "timestamp_ns",
    "frame_index",
    "camera",
    "camera_kind",
    "location",
)


def _png(array: np.ndarray) -> bytes:
    return cv2.imencode(".png", array)[1].tobytes()


def entry_members(
    key: str, kind: str, image: np.ndarray, depth: np.ndarray, mask: np.ndarray, *, record: dict
) -> list[tuple[str, bytes]]:
    """The tar members of one entry: its image (RGB JPEG or gray PNG), depth (uint16 mm PNG),
    mask PNG and JSON record."""
    if kind == "rgb":
        picture = (
            ".rgb.jpg",
            cv2.imencode(".jpg", cv2.cvtColor(image, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, 95])[
                1
            ].tobytes(),
        )
    else:
        picture = (".gray.png", _png(image))
    depth_mm = np.clip(np.round(depth * 1000), 0, 65535).astype(np.uint16)
    return [
        (key + picture[0], picture[1]),
        (key + ".depth.png", _png(depth_mm)),
        (key + ".mask.png", _png(mask)),
        (key + ".json", json.dumps(record).encode()),
    ]


def write_shard(path: Path, entries: list[list[tuple[str, bytes]]]) -> None:
    """One tar shard of entries (each its ``entry_members``), written atomically and
    reproducibly (mtime 0)."""
    with atomic_path(path) as tmp, tarfile.open(tmp, "w") as tar:
        for members in entries:
            for name, data in members:
                info = tarfile.TarInfo(name)
                info.size, info.mtime = len(data), 0  # reproducible tars
                tar.addfile(info, io.BytesIO(data))


def write_index(path: Path, rows: list[dict]) -> None:
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=INDEX_COLUMNS)
        w.writeheader()
        w.writerows(rows)
