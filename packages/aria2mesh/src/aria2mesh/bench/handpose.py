"""Placing the canonical hand: palm-frame targets to MANO wrist poses, finger closure curves."""

from __future__ import annotations

import itertools

import numpy as np
from scipy.spatial.transform import Rotation

from aria2mesh.io.canonical_hand import CanonicalHand
from aria2mesh.sim.lbs import pose_hand

# Digits as (MANO joints proximal -> distal); thumb last.
FINGERS = {"index": (1, 2, 3), "middle": (4, 5, 6), "ring": (10, 11, 12), "pinky": (7, 8, 9)}
THUMB = (13, 14, 15)
# Full closure (radians) of (MCP, PIP, DIP) and of the thumb as (twist, spread, bend) per joint.
FINGER_CLOSED = np.deg2rad([80.0, 95.0, 70.0])
# Within the anatomy prior's limits: CMC twist <= 45, spread <= 45, bend <= 45 degrees.
THUMB_CLOSED = np.deg2rad([[20.0, 15.0, 35.0], [0.0, 0.0, 60.0], [0.0, 0.0, 70.0]])
THUMB_OPPOSED = np.deg2rad([10.0, 30.0, 10.0])  # the thumb's CMC pose before closing


def palm_thickness(hand: CanonicalHand) -> float:
    """How far the palm's skin reaches out of the palm frame origin along its normal (m)."""
    palm = hand["rest_vertices"][hand["lbs_weights"].argmax(1) == 0]
    return float(((palm - hand["palm_origin"]) @ hand["palm_axes"][:, 0]).max())


def wrist_from_palm(
    hand: CanonicalHand,
    palm_rotation: np.ndarray,
    palm_origin: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """MANO wrist rotation and position that put the palm frame at (rotation, origin) in the world."""
    r = palm_rotation @ hand["palm_axes"].T
    return r, palm_origin - r @ (hand["palm_origin"] - hand["rest_joints"][0])


def local_from_euler(hand: CanonicalHand, euler: np.ndarray) -> np.ndarray:
    """(..., 15, 3) (twist, spread, bend) in the anatomical frames -> (..., 15, 3, 3) local rotations."""
    frames = hand["anatomy_frames"]
    e = euler * (np.array([-1.0, -1.0, 1.0]) if hand.side == "left" else 1.0)
    mats = Rotation.from_euler("XYZ", e.reshape(-1, 3)).as_matrix().reshape(*e.shape[:-1], 3, 3)
    return frames @ mats @ np.swapaxes(frames, -1, -2)


def closure_euler(closure: np.ndarray, thumb_opposition: float = 1.0) -> np.ndarray:
    """(..., 5) closures in [0, 1] (thumb, index, middle, ring, pinky) -> (..., 15, 3) Euler angles."""
    closure = np.asarray(closure, float)
    e = np.zeros((*closure.shape[:-1], 15, 3))
    for k, joints in enumerate(FINGERS.values()):
        for i, j in enumerate(joints):
            e[..., j - 1, 2] = closure[..., k + 1] * FINGER_CLOSED[i]
    e[..., 12, :] = thumb_opposition * THUMB_OPPOSED
    for i, j in enumerate(THUMB):
        e[..., j - 1, :] += closure[..., 0:1] * THUMB_CLOSED[i]
    return e


def finger_points(
    hand: CanonicalHand, wrist_rot: np.ndarray, wrist_pos: np.ndarray, fingers: np.ndarray, per_bone: int = 4
) -> dict[str, np.ndarray]:
    """Sample points along each digit's bones (world frame): name -> (B, k, 3), plus 'palm'."""
    posed = pose_hand(hand, wrist_rot, fingers, wrist_pos)
    lm = posed.landmarks
    chains = {
        "thumb": [1, 2, 3, 4],
        "index": [5, 6, 7, 8],
        "middle": [9, 10, 11, 12],
        "ring": [13, 14, 15, 16],
        "pinky": [17, 18, 19, 20],
    }
    t = np.linspace(0, 1, per_bone, endpoint=False)[1:]
    out = {}
    for name, ids in chains.items():
        segs = [
            lm[:, a][:, None] + t[None, :, None] * (lm[:, b] - lm[:, a])[:, None]
            for a, b in itertools.pairwise(ids)
        ]
        out[name] = np.concatenate([*segs, lm[:, ids[-1]][:, None]], 1)
    out["palm"] = posed.vertices[:, np.nonzero(hand["lbs_weights"].argmax(1) == 0)[0]]
    out["_landmarks"] = lm
    out["_vertices"] = posed.vertices
    return out
