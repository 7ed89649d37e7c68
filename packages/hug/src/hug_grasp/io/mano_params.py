"""Grasps as MANO parameters for smplx (``hug.mano_params`` v1, docs/formats.md §3a).

A ``hug.grasps`` file holds rotation matrices of one canonical hand; smplx's MANO layer takes
rotation vectors and the shape. With ``smplx.MANO(model, is_rhand=side == "right",
use_pca=False, flat_hand_mean=True)`` (the MANO model file the canonical hand was made from):

    layer(global_orient=global_orient, hand_pose=hand_pose, betas=betas, transl=transl)

poses the hand where the grasps put it: the joints are the grasps' MANO joints, and
``landmark_index`` of hand.npz orders joints + ``tip_vertex_ids`` vertices as their landmarks.

- ``global_orient`` (N, 3): the rotation vector of ``wrist_rotation``, radians.
- ``hand_pose`` (N, 45): the rotation vectors of ``finger_rotations`` (MANO joints 1..15 in
  MANO's order, each relative to its parent; zero = the flat template pose).
- ``transl`` (N, 3): ``wrist_position − rest_joints[0]``, metres in the grasps' frame.
- ``betas`` (N, 10): the canonical hand's shape, on every row.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from hug_grasp import __version__
from hug_grasp.errors import InputError
from hug_grasp.io.canonical_hand import CanonicalHand
from hug_grasp.io.grasps import Grasps
from hug_grasp.io.headers import read_npz
from hug_grasp.io.npz import finite_rows, write_npz

FORMAT, VERSION = "hug.mano_params", 1
SHAPES = {"global_orient": (3,), "hand_pose": (45,), "transl": (3,), "betas": (10,)}
SMPLX_ARGS = {"use_pca": False, "flat_hand_mean": True}  # with is_rhand from the side


@dataclass(frozen=True)
class ManoParams:
    """N grasps as smplx MANO inputs (module docstring); rotation vectors in radians, metres."""

    global_orient: np.ndarray  # (N, 3)
    hand_pose: np.ndarray  # (N, 45)
    transl: np.ndarray  # (N, 3)
    betas: np.ndarray  # (N, 10)
    side: str
    frame: str
    T_world_camera: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.global_orient)

    def as_dict(self) -> dict[str, np.ndarray]:
        """The four arrays by smplx's keyword names (float32)."""
        return {name: np.asarray(getattr(self, name), np.float32) for name in SHAPES}


def mano_params(grasps: Grasps, hand: CanonicalHand) -> ManoParams:
    """The smplx MANO parameters of ``grasps`` for ``hand``, the canonical hand they are of.

    Raises ``InputError`` when the grasps name another hand (checksum) or side."""
    if grasps.hand_checksum and grasps.hand_checksum != hand.checksum:
        raise InputError(
            f"{hand.path}: checksum {hand.checksum[:12]} is not the grasps' hand_checksum "
            f"{grasps.hand_checksum[:12]} (pass the canonical hand the grasps were made with)"
        )
    if grasps.side != hand.side:
        raise InputError(f"{hand.path}: a {hand.side} hand, the grasps are of a {grasps.side} hand")
    n = len(grasps)
    rotvec = Rotation.from_matrix(np.asarray(grasps.wrist_rotation, np.float64).reshape(-1, 3, 3)).as_rotvec()
    fingers = np.asarray(grasps.finger_rotations, np.float64).reshape(-1, 3, 3)
    pose = Rotation.from_matrix(fingers).as_rotvec().reshape(n, 45) if n else np.zeros((0, 45))
    betas = np.asarray(hand["betas"], np.float64).reshape(1, 10)
    rest_wrist = np.asarray(hand["rest_joints"], np.float64)[0]
    return ManoParams(
        global_orient=rotvec.reshape(n, 3),
        hand_pose=pose,
        transl=np.asarray(grasps.wrist_position, np.float64).reshape(n, 3) - rest_wrist,
        betas=np.repeat(betas, n, 0),
        side=grasps.side,
        frame=grasps.frame,
        T_world_camera=grasps.T_world_camera,
    )


def write_mano_params(
    path: str | os.PathLike[str], params: ManoParams, *, hand_checksum: str, source: str | None = None
) -> Path:
    """Write ``params`` atomically (float32 arrays; the header says how to build the smplx layer)."""
    T = params.T_world_camera
    header = {
        "format": FORMAT,
        "version": VERSION,
        "convention": "smplx",
        "smplx": {**SMPLX_ARGS, "is_rhand": params.side == "right"},
        "side": params.side,
        "frame": params.frame,
        "T_world_camera": None if T is None else np.asarray(T).tolist(),
        "hand_checksum": hand_checksum,
        "units": {"transl": "m", "global_orient": "rad", "hand_pose": "rad"},
        "source": source,
        "created_by": f"hug {__version__}",
    }
    return write_npz(path, header, params.as_dict())


def read_mano_params(path: str | os.PathLike[str]) -> tuple[ManoParams, dict]:
    """Load and check a ``hug.mano_params`` file: the four arrays with one N, finite. Returns the
    parameters and the header; an ``InputError`` names the file and the field otherwise."""
    path = Path(path)
    header, data = read_npz(path, FORMAT, VERSION)
    arrays, _ = finite_rows(path, data, SHAPES)
    if header.get("side") not in ("right", "left"):
        raise InputError(f"{path}: header side: expected 'right' or 'left', got {header.get('side')!r}")
    T = header.get("T_world_camera")
    return (
        ManoParams(
            **arrays,
            side=header["side"],
            frame=str(header.get("frame")),
            T_world_camera=None if T is None else np.asarray(T, np.float64),
        ),
        header,
    )
