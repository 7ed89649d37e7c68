"""Atomic PNG writing and reading of the stages' per-frame images."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from aria2mano.errors import InputError
from aria2mano.io.atomic import atomic_path


def write_png(path: Path, image: np.ndarray) -> Path:
    ok, buf = cv2.imencode(".png", image)
    if not ok:
        raise ValueError(f"{path}: PNG encoding failed")
    with atomic_path(path) as tmp:
        tmp.write_bytes(buf.tobytes())
    return path


def read_png(path: Path) -> np.ndarray:
    img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if img is None:
        raise InputError(f"{path}: missing or not a PNG")
    return img


def write_depth(path: Path, depth_m: np.ndarray) -> Path:
    """uint16 millimetres, 0 = invalid."""
    return write_png(path, np.clip(np.round(depth_m * 1000.0), 0, 65535).astype(np.uint16))


def read_depth(path: Path) -> np.ndarray:
    return read_png(path).astype(np.float32) / 1000.0
