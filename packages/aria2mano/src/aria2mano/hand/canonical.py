"""The canonical-hand file ``hand.npz`` (format ``hug.canonical_hand`` v1, docs/formats.md).

One fixed shape beta of one hand model with everything downstream packages need -- rest
joints, mesh, skinning, tips, landmark order, palm frame, anatomy frames -- so that neither
``hug`` nor ``aria2mesh`` needs MANO code or the licensed model.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from aria2mano import __version__
from aria2mano.errors import InputError
from aria2mano.hand.anatomy import anatomy_frames
from aria2mano.hand.landmarks import (
    MANO_JOINT_NAMES,
    OPENPOSE21_NAMES,
    OPENPOSE_FROM_MANO16_TIPS,
    TIP_VERTEX_IDS,
)
from aria2mano.hand.model_file import ManoModel
from aria2mano.io.atomic import atomic_path
from aria2mano.io.headers import read_npz

FORMAT, VERSION = "hug.canonical_hand", 1
# What is computed here (matrix products, cross products) can differ in its last bits between
# BLAS kernels and CPUs (OPENBLAS_CORETYPE alone changes 1e-16 of the joints). Rounded to these
# decimals (nanometres; 1e-9 of a unit axis), one model and beta give the same file and checksum
# on every machine, so a hand baked on one is the hand of grasps recovered on another.
BAKED_DECIMALS = 9


@dataclass(frozen=True)
class CanonicalHand:
    """A canonical hand: the header dict and the arrays of the file (metres, MANO frame)."""

    header: dict
    arrays: dict[str, np.ndarray]

    @property
    def checksum(self) -> str:
        return str(self.header["checksum"])


def array_checksum(arrays: dict[str, np.ndarray]) -> str:
    """sha256 over (name, dtype, shape, bytes) of every array, in sorted name order."""
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(name.encode())
        h.update(a.dtype.str.encode())
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def palm_frame(joints: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Palm frame at rest: origin (3,) and axes (3, 3) as columns x, y, z (docs/conventions.md).

    z points from the wrist to the middle MCP, x out of the palmar surface (the palm faces -y
    on both sides), y = z cross x: toward the thumb on a right hand, away from it on a left.
    """
    wrist, mcps = joints[0], joints[[1, 4, 10, 7]]  # index, middle, ring, pinky MCP
    origin = np.vstack([wrist[None], mcps]).mean(0)
    z = joints[4] - wrist
    z /= np.linalg.norm(z)
    # Palm normal from the index and pinky MCPs; the palm faces -y in the MANO frame.
    n = np.cross(joints[1] - wrist, joints[7] - wrist)
    if n[1] > 0:
        n = -n
    x = n - (n @ z) * z
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return origin, np.stack([x, y, z], axis=1)


# A person's hand, wrist to middle fingertip (adults 16-22 cm); beyond this a beta is a typo.
HAND_LENGTH_M = (0.10, 0.30)


def make_canonical_hand(model: ManoModel, betas: ArrayLike) -> CanonicalHand:
    """Bake one shape of ``model`` into a canonical hand. Raises ``InputError`` for betas that
    are not 10 finite numbers or give a hand outside ``HAND_LENGTH_M``."""
    betas = np.asarray(betas, dtype=np.float64)
    if betas.shape != (10,):
        raise InputError(f"beta: expected 10 values, got {betas.size}")
    if not np.all(np.isfinite(betas)):
        raise InputError("beta: contains NaN or infinite values")
    verts = np.round(model.v_template + model.shapedirs @ betas, BAKED_DECIMALS)
    joints = np.round(model.J_regressor @ verts, BAKED_DECIMALS)
    length_m = float(np.linalg.norm(verts[TIP_VERTEX_IDS[2]] - joints[0]))  # wrist to middle tip
    if not HAND_LENGTH_M[0] <= length_m <= HAND_LENGTH_M[1]:
        raise InputError(
            f"beta {np.round(betas, 3).tolist()}: gives a hand {100 * length_m:.1f} cm from wrist to middle "
            f"tip, expected {100 * HAND_LENGTH_M[0]:.0f}-{100 * HAND_LENGTH_M[1]:.0f} cm (a person's; MANO "
            "betas lie within about ±3)"
        )
    origin, axes = (np.round(a, BAKED_DECIMALS) for a in palm_frame(joints))
    arrays: dict[str, np.ndarray] = {
        "betas": betas,
        "rest_joints": joints,
        "parents": model.parents.astype(np.int64),
        "rest_vertices": verts,
        "faces": model.faces.astype(np.int64),
        "lbs_weights": model.weights,
        "tip_vertex_ids": np.array(TIP_VERTEX_IDS, dtype=np.int64),
        "landmark_index": np.array(OPENPOSE_FROM_MANO16_TIPS, dtype=np.int64),
        "palm_origin": origin,
        "palm_axes": axes,
        # Template frames at beta = 0, as the anatomy prior defines them.
        "anatomy_frames": np.round(anatomy_frames(model.rest_joints(), model.side), BAKED_DECIMALS),
    }
    if model.has_pose_blendshapes:
        arrays["posedirs"] = model.posedirs
    header = {
        "format": FORMAT,
        "version": VERSION,
        "side": model.side,
        "source": model.source,
        "model_file": model.path.name,
        "model_sha256": model.sha256,
        "betas": betas.tolist(),
        "joint_names": list(MANO_JOINT_NAMES),
        "landmark_names": list(OPENPOSE21_NAMES),
        "checksum": array_checksum(arrays),
        "created_by": f"aria2mano {__version__}",
    }
    return CanonicalHand(header=header, arrays=arrays)


def save_canonical_hand(hand: CanonicalHand, path: str | os.PathLike[str]) -> Path:
    path = Path(path)
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        np.savez(f, header=np.array(json.dumps(hand.header)), **hand.arrays)  # pyright: ignore[reportArgumentType]  # numpy's stub: **arrays could name allow_pickle
    return path


def load_canonical_hand(path: str | os.PathLike[str]) -> CanonicalHand:
    """Read and verify a canonical-hand file (format, version, checksum)."""
    path = Path(path)
    header, arrays = read_npz(path, FORMAT, VERSION)
    if array_checksum(arrays) != header.get("checksum"):
        raise InputError(f"{path}: checksum mismatch (the arrays were modified or truncated)")
    return CanonicalHand(header=header, arrays=arrays)
