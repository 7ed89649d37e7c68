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
    """(wrist position, wrist rotation, 15 local finger rotations) -> (B, 21, 3) landmarks."""

    def __init__(self, hand: CanonicalHand) -> None:
        tips = np.asarray(hand["tip_vertex_ids"], np.int64)
        self.rest_joints = np.asarray(hand["rest_joints"], np.float64)
        self.tip_rest = np.asarray(hand["rest_vertices"], np.float64)[tips]
        self.tip_weights = np.asarray(hand["lbs_weights"], np.float64)[tips]  # (5, 16)
        self.landmark_index = np.asarray(hand["landmark_index"], np.int64)
        self.parents = [int(p) for p in hand["parents"]]
        self.tip_posedirs = (  # (778, 3, 135) -> the tips' rows, (5 * 3, 135)
            np.asarray(hand["posedirs"], np.float64)[tips].reshape(15, 135)
            if "posedirs" in hand.arrays
            else None
        )

    def __call__(
        self, wrist_position: np.ndarray, wrist_rotation: np.ndarray, finger_rotations: np.ndarray
    ) -> np.ndarray:
        """(B, 3) metres, (B, 3, 3), (B, 15, 3, 3) -> (B, 21, 3) float64 landmarks, same frame."""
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
        trans = P - np.einsum("bkij,kj->bki", R, j)  # joint k maps rest x to R_k x + trans_k
        v = np.broadcast_to(self.tip_rest, (b, 5, 3))
        if self.tip_posedirs is not None:
            feature = (finger_rotations - np.eye(3)).reshape(b, 135)
            v = v + (feature @ self.tip_posedirs.T).reshape(b, 5, 3)
        Rb = np.einsum("vj,bjik->bvik", self.tip_weights, R)
        tb = np.einsum("vj,bji->bvi", self.tip_weights, trans)
        tips = np.einsum("bvik,bvk->bvi", Rb, v) + tb
        return np.concatenate([P, tips], 1)[:, self.landmark_index]
