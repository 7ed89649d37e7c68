"""Reader of the canonical-hand file ``hand.npz`` (format hug.canonical_hand v1).

The file is written by ``aria2mano hand export``; this package only reads it, through the
format (docs/formats.md), never through aria2mano's code.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aria2mesh.errors import InputError
from aria2mesh.io.headers import read_npz

FORMAT, VERSION = "hug.canonical_hand", 1
REQUIRED: dict[str, tuple[int, ...]] = {
    "betas": (10,),
    "rest_joints": (16, 3),
    "parents": (16,),
    "rest_vertices": (778, 3),
    "faces": (1538, 3),
    "lbs_weights": (778, 16),
    "tip_vertex_ids": (5,),
    "landmark_index": (21,),
    "palm_origin": (3,),
    "palm_axes": (3, 3),
    "anatomy_frames": (15, 3, 3),
}


@dataclass(frozen=True)
class CanonicalHand:
    """One fixed-shape hand: metres, in the MANO frame of its side, at zero pose."""

    path: Path
    header: dict
    arrays: dict[str, np.ndarray]

    @property
    def side(self) -> str:
        return str(self.header["side"])

    @property
    def checksum(self) -> str:
        return str(self.header["checksum"])

    def __getitem__(self, name: str) -> np.ndarray:
        return self.arrays[name]


def array_checksum(arrays: dict[str, np.ndarray]) -> str:
    """sha256 over (name, dtype, shape, bytes) of every array, in sorted name order."""
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        for part in (name.encode(), a.dtype.str.encode(), str(a.shape).encode(), a.tobytes()):
            h.update(part)
    return h.hexdigest()


def load_canonical_hand(path: str | os.PathLike[str]) -> CanonicalHand:
    """Read a canonical hand and check its format, version, array shapes, checksum and
    plausibility (``check_plausible``)."""
    path = Path(path)
    header, arrays = read_npz(path, FORMAT, VERSION)
    for name, shape in REQUIRED.items():
        if name not in arrays:
            raise InputError(f"{path}: missing array {name!r}")
        if arrays[name].shape != shape:
            raise InputError(f"{path}: {name} has shape {arrays[name].shape}, expected {shape}")
    if array_checksum(arrays) != header.get("checksum"):
        raise InputError(f"{path}: checksum mismatch (the arrays were modified or truncated)")
    check_plausible(path, header, arrays)
    return CanonicalHand(path=path, header=header, arrays=arrays)


def check_plausible(path: Path, header: dict, arrays: dict[str, np.ndarray]) -> None:
    """What the checksum cannot tell: a side, finite numbers and indices inside their arrays
    (its writer may have been given NaN)."""
    if header.get("side") not in ("right", "left"):
        raise InputError(f"{path}: side: expected 'right' or 'left', got {header.get('side')!r}")
    for name, a in arrays.items():
        if np.issubdtype(a.dtype, np.floating) and not np.isfinite(a).all():
            raise InputError(f"{path}: {name}: {int((~np.isfinite(a)).sum())} values are NaN or infinite")
    for name, count in (("faces", 778), ("tip_vertex_ids", 778), ("landmark_index", 21)):
        a = arrays[name]
        if not np.issubdtype(a.dtype, np.integer) or a.min() < 0 or a.max() >= count:
            raise InputError(f"{path}: {name}: expected integer indices in 0..{count - 1}")


def describe(hand: CanonicalHand) -> str:
    """A few human-readable lines about a canonical hand."""
    v, j = hand["rest_vertices"], hand["rest_joints"]
    length = np.linalg.norm(v[hand["tip_vertex_ids"][2]] - j[0])
    return "\n".join(
        [
            f"{hand.path}: {FORMAT} v{VERSION}, {hand.side} hand from {hand.header['source']} "
            f"({hand.header['model_file']})",
            f"  vertices {len(v)}, faces {len(hand['faces'])}, joints {len(j)}, "
            f"pose blend shapes {'yes' if 'posedirs' in hand.arrays else 'no'}",
            f"  wrist to middle tip {length * 100:.1f} cm, checksum {hand.checksum[:16]}",
        ]
    )
