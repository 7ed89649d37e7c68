"""Grasps files ``*.grasps.npz`` (format hug.grasps v1, docs/formats.md): read, validate, write."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from aria2mesh import __version__
from aria2mesh.errors import InputError
from aria2mesh.io.atomic import atomic_path
from aria2mesh.io.headers import read_npz

FORMAT, VERSION = "hug.grasps", 1


@dataclass
class Grasps:
    """N grasps of one canonical hand; positions in metres in ``frame``."""

    wrist_position: np.ndarray  # (N, 3)
    wrist_rotation: np.ndarray  # (N, 3, 3)
    finger_rotations: np.ndarray  # (N, 15, 3, 3) local, identity = flat
    landmarks: np.ndarray  # (N, 21, 3) OpenPose order
    frame: str = "world"
    hand_checksum: str = ""
    side: str = "right"
    T_world_camera: np.ndarray | None = None
    object_id: np.ndarray | None = None  # (N,) str
    view_id: np.ndarray | None = None
    score: np.ndarray | None = None
    seed: int | None = None
    extra: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.wrist_position)

    def subset(self, index: np.ndarray) -> Grasps:
        pick = lambda a: None if a is None else a[index]
        return Grasps(
            self.wrist_position[index],
            self.wrist_rotation[index],
            self.finger_rotations[index],
            self.landmarks[index],
            self.frame,
            self.hand_checksum,
            self.side,
            self.T_world_camera,
            pick(self.object_id),
            pick(self.view_id),
            pick(self.score),
            self.seed,
            dict(self.extra),
        )

    @staticmethod
    def concatenate(parts: list[Grasps]) -> Grasps:
        first = parts[0]
        join = lambda name: np.concatenate([getattr(p, name) for p in parts])
        cat = lambda name: None if getattr(first, name) is None else join(name)
        return Grasps(
            join("wrist_position"),
            join("wrist_rotation"),
            join("finger_rotations"),
            join("landmarks"),
            first.frame,
            first.hand_checksum,
            first.side,
            first.T_world_camera,
            cat("object_id"),
            cat("view_id"),
            cat("score"),
            first.seed,
        )


def _check_rotations(name: str, r: np.ndarray, path: Path) -> None:
    err = np.abs(r @ np.swapaxes(r, -1, -2) - np.eye(3)).max(initial=0.0)
    det = np.linalg.det(r) if r.size else np.ones(1)
    if err > 1e-4 or np.abs(det - 1).max(initial=0.0) > 1e-4:
        raise InputError(f"{path}: {name} are not rotation matrices (max |R R^T - I| = {err:.2g})")


def read_grasps(path: str | os.PathLike[str]) -> Grasps:
    """Load and validate: format, version, shapes, finite values, orthonormal rotations, frame."""
    path = Path(path)
    header, arrays = read_npz(path, FORMAT, VERSION)
    if header.get("frame") not in ("world", "camera"):
        raise InputError(f"{path}: header.frame must be 'world' or 'camera', got {header.get('frame')!r}")
    shapes = {
        "wrist_position": (3,),
        "wrist_rotation": (3, 3),
        "finger_rotations": (15, 3, 3),
        "landmarks": (21, 3),
    }
    n = None
    for name, tail in shapes.items():
        if name not in arrays:
            raise InputError(f"{path}: missing array {name!r}")
        a = arrays[name]
        if a.shape[1:] != tail or (n is not None and len(a) != n):
            raise InputError(f"{path}: {name} has shape {a.shape}, expected (N, {', '.join(map(str, tail))})")
        if not np.isfinite(a).all():
            raise InputError(f"{path}: {name} contains NaN or infinite values")
        n = len(a)
    _check_rotations("wrist_rotation", arrays["wrist_rotation"].astype(np.float64), path)
    _check_rotations("finger_rotations", arrays["finger_rotations"].astype(np.float64), path)
    t_wc = header.get("T_world_camera")
    if header["frame"] == "camera" and t_wc is None:
        raise InputError(f"{path}: camera-frame grasps need header.T_world_camera")
    optional = {}
    for name in ("object_id", "view_id", "score"):
        if name in arrays:
            if len(arrays[name]) != n:
                raise InputError(f"{path}: {name} has {len(arrays[name])} entries, expected {n}")
            optional[name] = arrays[name]
    return Grasps(
        arrays["wrist_position"].astype(np.float64),
        arrays["wrist_rotation"].astype(np.float64),
        arrays["finger_rotations"].astype(np.float64),
        arrays["landmarks"].astype(np.float64),
        header["frame"],
        str(header.get("hand_checksum", "")),
        str(header.get("side", "right")),
        None if t_wc is None else np.asarray(t_wc, float),
        seed=header.get("seed"),
        **optional,
    )


def write_grasps(grasps: Grasps, path: str | os.PathLike[str]) -> Path:
    path = Path(path)
    header = {
        "format": FORMAT,
        "version": VERSION,
        "frame": grasps.frame,
        "hand_checksum": grasps.hand_checksum,
        "side": grasps.side,
        "seed": grasps.seed,
        "created_by": f"aria2mesh {__version__}",
        "T_world_camera": None if grasps.T_world_camera is None else grasps.T_world_camera.tolist(),
        **grasps.extra,
    }
    arrays = {
        "wrist_position": grasps.wrist_position.astype(np.float32),
        "wrist_rotation": grasps.wrist_rotation.astype(np.float32),
        "finger_rotations": grasps.finger_rotations.astype(np.float32),
        "landmarks": grasps.landmarks.astype(np.float32),
    }
    for name in ("object_id", "view_id"):
        if getattr(grasps, name) is not None:
            arrays[name] = np.asarray(getattr(grasps, name)).astype(str)
    if grasps.score is not None:
        arrays["score"] = grasps.score.astype(np.float32)
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        np.savez(f, header=np.array(json.dumps(header)), **arrays)  # pyright: ignore[reportArgumentType]  # numpy's stub: **arrays could name allow_pickle
    return path
