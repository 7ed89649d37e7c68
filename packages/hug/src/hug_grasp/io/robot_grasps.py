"""Retargeted grasps, ``hug.robot_grasps`` v1 (docs/formats.md §11a): what ``hug retarget``
writes and the execution plan reads, one row per MANO grasp."""

from __future__ import annotations

import os
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from hug_grasp import __version__
from hug_grasp.errors import InputError
from hug_grasp.io.headers import read_npz
from hug_grasp.io.npz import write_npz

FORMAT, VERSION = "hug.robot_grasps", 1


@dataclass
class RobotGrasps:
    robot: str
    joint_names: list[str]  # actuated, in command order
    q: np.ndarray  # (N, n) radians at the grasp
    q_pregrasp: np.ndarray  # (N, n) radians (the open pose)
    T_robot: np.ndarray  # (N, 4, 4) robot hand frame at the grasp, in `frame`
    T_pregrasp: np.ndarray  # (N, 4, 4) at the pre-grasp
    tip_error_m: np.ndarray  # (N, fingers) distance of each robot fingertip to its landmark
    reachable: np.ndarray  # (N,) bool: every fingertip within max_error_m
    frame: str
    T_world_camera: np.ndarray | None = None
    object_id: np.ndarray | None = None
    header: dict | None = None

    def __len__(self) -> int:
        return len(self.q)

    def select(self, index) -> RobotGrasps:
        """The grasps at ``index`` (indices, a slice or a boolean mask), with their per-grasp fields."""
        per_grasp = ("q", "q_pregrasp", "T_robot", "T_pregrasp", "tip_error_m", "reachable", "object_id")
        return replace(
            self, **{n: None if getattr(self, n) is None else getattr(self, n)[index] for n in per_grasp}
        )


def write_robot_grasps(path: str | os.PathLike[str], g: RobotGrasps, **extra: object) -> Path:
    header = {
        "format": FORMAT,
        "version": VERSION,
        "robot": g.robot,
        "joint_names": g.joint_names,
        "frame": g.frame,
        "created_by": f"hug {__version__}",
        "T_world_camera": None if g.T_world_camera is None else np.asarray(g.T_world_camera).tolist(),
        **extra,
    }
    arrays = {
        "q": g.q,
        "q_pregrasp": g.q_pregrasp,
        "T_robot": g.T_robot,
        "T_pregrasp": g.T_pregrasp,
        "tip_error_m": g.tip_error_m,
        "reachable": g.reachable.astype(bool),
    }
    if g.object_id is not None:
        arrays["object_id"] = np.asarray(g.object_id).astype(str)
    return write_npz(path, header, arrays)


def read_robot_grasps(path: str | os.PathLike[str]) -> RobotGrasps:
    path = Path(path)
    header, data = read_npz(path, FORMAT, VERSION)
    missing = [
        k for k in ("q", "q_pregrasp", "T_robot", "T_pregrasp", "tip_error_m", "reachable") if k not in data
    ]
    if missing:
        raise InputError(f"{path}: missing array {missing[0]!r}")
    T = header.get("T_world_camera")
    return RobotGrasps(
        header["robot"],
        list(header["joint_names"]),
        data["q"],
        data["q_pregrasp"],
        data["T_robot"],
        data["T_pregrasp"],
        data["tip_error_m"],
        data["reachable"],
        header["frame"],
        None if T is None else np.asarray(T),
        data.get("object_id"),
        header,
    )
