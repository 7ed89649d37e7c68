"""``hug.grasps`` v1 files (docs/formats.md §3): N grasps of one canonical hand in one frame.

``hug predict`` writes camera-frame files, ``hug bench`` world-frame ones; ``hug retarget`` reads
any. Reading applies the format's checks (shapes, finiteness, rotations) and fails with one line
naming the file.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import numpy as np

from hug_grasp import __version__
from hug_grasp.errors import InputError
from hug_grasp.io.headers import read_npz
from hug_grasp.io.npz import finite_rows, write_npz

FORMAT, VERSION = "hug.grasps", 1
SHAPES = {
    "wrist_position": (3,),
    "wrist_rotation": (3, 3),
    "finger_rotations": (15, 3, 3),
    "landmarks": (21, 3),
}


@dataclass
class Grasps:
    """Positions in metres in ``frame`` ("camera" or "world"); rotations as 3 x 3 matrices."""

    wrist_position: np.ndarray  # (N, 3) MANO joint 0
    wrist_rotation: np.ndarray  # (N, 3, 3) global root rotation
    finger_rotations: np.ndarray  # (N, 15, 3, 3) local rotations of joints 1..15
    landmarks: np.ndarray  # (N, 21, 3) OpenPose order
    frame: str
    hand_checksum: str = ""
    side: str = "right"
    T_world_camera: np.ndarray | None = None
    object_id: np.ndarray | None = None
    view_id: np.ndarray | None = None
    score: np.ndarray | None = None
    header: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.wrist_position)

    def select(self, index: np.ndarray) -> Grasps:
        """The grasps at ``index`` (indices or a boolean mask), with their per-grasp fields."""
        rows: dict[str, Any] = {
            name: None if getattr(self, name) is None else np.asarray(getattr(self, name))[index]
            for name in (*SHAPES, "object_id", "view_id", "score")
        }
        return Grasps(
            **rows,
            frame=self.frame,
            hand_checksum=self.hand_checksum,
            side=self.side,
            T_world_camera=self.T_world_camera,
            header=dict(self.header),
        )

    def to_world(self) -> Grasps:
        """Camera-frame grasps -> the world frame of their ``T_world_camera``."""
        T = cast(np.ndarray, self.T_world_camera)  # camera-frame grasps have one
        R, t = T[:3, :3], T[:3, 3]
        return Grasps(
            wrist_position=self.wrist_position @ R.T + t,
            wrist_rotation=R @ self.wrist_rotation,
            finger_rotations=self.finger_rotations,
            landmarks=self.landmarks @ R.T + t,
            frame="world",
            hand_checksum=self.hand_checksum,
            side=self.side,
            object_id=self.object_id,
            view_id=self.view_id,
            score=self.score,
        )

    @staticmethod
    def concatenate(parts: list[Grasps]) -> Grasps:
        """One world-frame set of several (a non-empty list) grasp sets of the same hand."""
        names = (*SHAPES, "object_id", "view_id")
        arrays: dict[str, Any] = {name: np.concatenate([getattr(p, name) for p in parts]) for name in names}
        scored = all(p.score is not None for p in parts)
        score = np.concatenate(cast("list[np.ndarray]", [p.score for p in parts])) if scored else None
        return Grasps(
            **arrays, frame="world", hand_checksum=parts[0].hand_checksum, side=parts[0].side, score=score
        )


def write_grasps(
    path: str | os.PathLike[str], grasps: Grasps, seed: int | None = None, **extra: object
) -> Path:
    header = {
        "format": FORMAT,
        "version": VERSION,
        "frame": grasps.frame,
        "hand_checksum": grasps.hand_checksum,
        "side": grasps.side,
        "seed": seed,
        "created_by": f"hug {__version__}",
        "T_world_camera": None
        if grasps.T_world_camera is None
        else np.asarray(grasps.T_world_camera).tolist(),
        **extra,
    }
    arrays = {name: np.asarray(getattr(grasps, name), np.float32) for name in SHAPES}
    for name in ("object_id", "view_id"):
        if getattr(grasps, name) is not None:
            arrays[name] = np.asarray(getattr(grasps, name)).astype(str)
    if grasps.score is not None:
        arrays["score"] = np.asarray(grasps.score, np.float32)
    return write_npz(path, header, arrays)


def read_grasps(path: str | os.PathLike[str]) -> Grasps:
    """Load and check a grasps file; every failed check is an ``InputError`` naming the file."""
    path = Path(path)
    header, data = read_npz(path, FORMAT, VERSION)
    if header.get("frame") not in ("camera", "world"):
        raise InputError(f"{path}: header frame: expected 'camera' or 'world', got {header.get('frame')!r}")
    arrays, n = finite_rows(path, data, SHAPES)
    for name in ("wrist_rotation", "finger_rotations"):
        r = arrays[name].reshape(-1, 3, 3)
        if len(r) and (
            np.abs(r @ r.transpose(0, 2, 1) - np.eye(3)).max() > 1e-4
            or np.abs(np.linalg.det(r) - 1).max() > 1e-4
        ):
            raise InputError(f"{path}: {name}: expected rotation matrices")
    T = header.get("T_world_camera")
    if header["frame"] == "camera" and T is None:
        raise InputError(f"{path}: a camera-frame file needs T_world_camera in its header")
    optional = {}
    for name in ("object_id", "view_id", "score"):
        if name in data:
            if len(data[name]) != n:
                raise InputError(f"{path}: {name}: expected {n} entries, got {len(data[name])}")
            optional[name] = data[name]
    return Grasps(
        **arrays,
        frame=header["frame"],
        hand_checksum=header.get("hand_checksum", ""),
        side=header.get("side", "right"),
        T_world_camera=None if T is None else np.asarray(T, np.float64),
        header=header,
        **optional,
    )
