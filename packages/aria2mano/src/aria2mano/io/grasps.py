"""Writing ``hug.grasps`` v1 files (docs/formats.md §3): N grasps of one hand in one frame."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from aria2mano import __version__
from aria2mano.io.atomic import atomic_path


def write_grasps(
    path: str | os.PathLike[str],
    wrist_position: np.ndarray,
    wrist_rotation: np.ndarray,
    finger_rotations: np.ndarray,
    landmarks: np.ndarray,
    *,
    frame: str,
    hand_checksum: str,
    side: str,
    view_id: list[str] | None = None,
    object_id: list[str] | None = None,
    score: np.ndarray | None = None,
    T_world_camera: np.ndarray | None = None,
    seed: int | None = None,
    **extra: object,
) -> Path:
    header = {
        "format": "hug.grasps",
        "version": 1,
        "frame": frame,
        "hand_checksum": hand_checksum,
        "side": side,
        "seed": seed,
        "created_by": f"aria2mano {__version__}",
        "T_world_camera": None if T_world_camera is None else np.asarray(T_world_camera).tolist(),
        **extra,
    }
    arrays = {
        "wrist_position": np.asarray(wrist_position, np.float32),
        "wrist_rotation": np.asarray(wrist_rotation, np.float32),
        "finger_rotations": np.asarray(finger_rotations, np.float32),
        "landmarks": np.asarray(landmarks, np.float32),
    }
    for name, values in (("view_id", view_id), ("object_id", object_id)):
        if values is not None:
            arrays[name] = np.asarray(values).astype(str)
    if score is not None:
        arrays["score"] = np.asarray(score, np.float32)
    with atomic_path(Path(path)) as tmp, open(tmp, "wb") as f:
        np.savez(f, header=np.array(json.dumps(header)), **arrays)  # pyright: ignore[reportArgumentType]  # numpy's stub: **arrays could name allow_pickle
    return Path(path)
