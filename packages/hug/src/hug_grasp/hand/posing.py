"""Posing the canonical hand (hand.npz) in NumPy: the 21 landmarks of grasps, for prediction.

The same forward pass as ``hand/kinematics.py`` (which is differentiable, for the training
loss), without torch (docs/formats.md §2 "Posing"): the 16 joints by forward kinematics from
the rest joints, the five fingertip vertices by linear blend skinning (with the pose blend
shapes when the file has them), in OpenPose order through the file's ``landmark_index``. A
test checks the two agree.
"""

from __future__ import annotations

import numpy as np

from hug_grasp.io.canonical_hand import CanonicalHand

# Joints of each depth of the MANO tree below the root; level k+1's parents are level k.
TREE_LEVELS = ((1, 4, 7, 10, 13), (2, 5, 8, 11, 14), (3, 6, 9, 12, 15))


class HandPosing:
    """(wrist position, wrist rotation, 15 local finger rotations) -> (B, 21, 3) landmarks, or
    (B, 778, 3) vertices of the whole hand (:meth:`vertices`)."""

    def __init__(self, hand: CanonicalHand) -> None:
        tips = np.asarray(hand["tip_vertex_ids"], np.int64)
        self.rest_joints = np.asarray(hand["rest_joints"], np.float64)
        self.rest_vertices = np.asarray(hand["rest_vertices"], np.float64)
        self.weights = np.asarray(hand["lbs_weights"], np.float64)  # (778, 16)
        self.faces = np.asarray(hand["faces"], np.int64)
        self.tips = tips
        self.landmark_index = np.asarray(hand["landmark_index"], np.int64)
        self.parents = [int(p) for p in hand["parents"]]
        self.posedirs = (  # (778, 3, 135) -> (778 * 3, 135)
            np.asarray(hand["posedirs"], np.float64).reshape(-1, 135) if "posedirs" in hand.arrays else None
        )

    def _joints(self, wrist_position, wrist_rotation, finger_rotations):
        """Forward kinematics: each joint's global rotation R (B, 16, 3, 3), position P (B, 16, 3)
        and the translation that maps a rest point x to R x + trans (B, 16, 3)."""
        b = len(wrist_position)
        j = self.rest_joints
        R = np.empty((b, 16, 3, 3))
        P = np.empty((b, 16, 3))
        R[:, 0], P[:, 0] = wrist_rotation, wrist_position
        for level in TREE_LEVELS:
            for k in level:
                p = self.parents[k]
                R[:, k] = R[:, p] @ finger_rotations[:, k - 1]
                P[:, k] = P[:, p] + R[:, p] @ (j[k] - j[p])
        return R, P, P - np.einsum("bkij,kj->bki", R, j)

    def _skin(self, rows: np.ndarray, finger_rotations: np.ndarray, R, trans) -> np.ndarray:
        """Linear blend skinning of the rest vertices ``rows`` (with the pose blend shapes)."""
        b = len(finger_rotations)
        v = np.broadcast_to(self.rest_vertices[rows], (b, len(rows), 3))
        if self.posedirs is not None:
            feature = (finger_rotations - np.eye(3)).reshape(b, 135)
            dirs = self.posedirs.reshape(-1, 3, 135)[rows].reshape(-1, 135)
            v = v + (feature @ dirs.T).reshape(b, len(rows), 3)
        w = self.weights[rows]
        Rb = np.einsum("vj,bjik->bvik", w, R)
        tb = np.einsum("vj,bji->bvi", w, trans)
        return np.einsum("bvik,bvk->bvi", Rb, v) + tb

    def __call__(
        self, wrist_position: np.ndarray, wrist_rotation: np.ndarray, finger_rotations: np.ndarray
    ) -> np.ndarray:
        """(B, 3) metres, (B, 3, 3), (B, 15, 3, 3) -> (B, 21, 3) float64 landmarks, same frame."""
        R, P, trans = self._joints(wrist_position, wrist_rotation, finger_rotations)
        tips = self._skin(self.tips, finger_rotations, R, trans)
        return np.concatenate([P, tips], 1)[:, self.landmark_index]

    def vertices(
        self, wrist_position: np.ndarray, wrist_rotation: np.ndarray, finger_rotations: np.ndarray
    ) -> np.ndarray:
        """(B, 3), (B, 3, 3), (B, 15, 3, 3) -> (B, 778, 3) float64 vertices of the posed hand
        (triangles :attr:`faces`), same frame."""
        R, _, trans = self._joints(wrist_position, wrist_rotation, finger_rotations)
        return self._skin(np.arange(len(self.rest_vertices)), finger_rotations, R, trans)
