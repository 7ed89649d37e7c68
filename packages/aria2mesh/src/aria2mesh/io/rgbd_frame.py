"""Writing ``hug.rgbd_frame`` v1 files (docs/formats.md §9a): one rendered RGB-D view with its
labels, intrinsics, pose and per-object clicks, as ``hug predict --rgbd`` and ``hug bench`` read it."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from aria2mesh.io.atomic import atomic_path

FORMAT, VERSION = "hug.rgbd_frame", 1


def write_rgbd_frame(
    path: Path,
    frame,
    K: np.ndarray,
    T_world_camera: np.ndarray,
    clicks: dict,
    *,
    compressed: bool = False,
    **header: object,
) -> Path:
    """``frame`` (``sim.render.Frame``: rgb, depth in metres, labels) and its camera, with
    ``clicks`` (object name -> [u, v]) and any further header fields; written atomically."""
    doc = {"format": FORMAT, "version": VERSION, "clicks": clicks, **header}
    save = np.savez_compressed if compressed else np.savez
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        save(
            f,
            header=np.array(json.dumps(doc)),
            rgb=frame.rgb,
            depth=frame.depth,
            labels=frame.labels.astype(np.int32),
            K=K,
            T_world_camera=T_world_camera,
        )
    return path
