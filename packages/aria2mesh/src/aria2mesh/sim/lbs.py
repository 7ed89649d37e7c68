"""Posing a canonical hand (hand.npz) with linear blend skinning, in numpy.

The canonical hand carries its rest joints, mesh, weights and optional pose blend shapes, so the
MANO forward pass is reproduced here without MANO code (docs/formats.md, "Posing").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aria2mesh.io.canonical_hand import CanonicalHand

# Joints of each depth of the MANO tree below the root; level k+1's parents are level k.
TREE_LEVELS = ((1, 4, 7, 10, 13), (2, 5, 8, 11, 14), (3, 6, 9, 12, 15))


@dataclass(frozen=True)
class PosedHand:
    vertices: np.ndarray  # (B, 778, 3) metres
    joints: np.ndarray  # (B, 16, 3)
    landmarks: np.ndarray  # (B, 21, 3), OpenPose order
    rotations: np.ndarray  # (B, 16, 3, 3) global joint rotations
    translations: np.ndarray  # (B, 16, 3): joint j moves rest points x to R_j x + t_j

    def skin(self, points: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """Pose extra rest-frame points (P, 3) with skinning weights (P, 16): (B, P, 3)."""
        r = np.einsum("pj,bjik->bpik", weights, self.rotations)
        t = np.einsum("pj,bji->bpi", weights, self.translations)
        return np.einsum("bpik,pk->bpi", r, points) + t


def pose_hand(
    hand: CanonicalHand,
    wrist_rotation: np.ndarray,
    finger_rotations: np.ndarray,
    wrist_position: np.ndarray | None = None,
) -> PosedHand:
    """(B, 3, 3) root rotations, (B, 15, 3, 3) local finger rotations, (B, 3) wrist positions.

    ``wrist_position`` is where MANO joint 0 ends up (None keeps the rest position).
    """
    j_rest, parents = hand["rest_joints"], hand["parents"]
    b = len(finger_rotations)
    local = np.concatenate([wrist_rotation[:, None], finger_rotations], 1)  # (B, 16, 3, 3)
    v = np.broadcast_to(hand["rest_vertices"], (b, 778, 3)).copy()
    if "posedirs" in hand.arrays:
        feature = (local[:, 1:] - np.eye(3)).reshape(b, 135)
        v += np.einsum("bk,vck->bvc", feature, hand["posedirs"])
    rot = np.empty((b, 16, 3, 3))
    pos = np.empty((b, 16, 3))
    rot[:, 0], pos[:, 0] = local[:, 0], j_rest[0]
    for level in TREE_LEVELS:
        for j in level:
            p = parents[j]
            rot[:, j] = rot[:, p] @ local[:, j]
            pos[:, j] = np.einsum("bij,j->bi", rot[:, p], j_rest[j] - j_rest[p]) + pos[:, p]
    trans = pos - np.einsum("bjik,jk->bji", rot, j_rest)
    weights = hand["lbs_weights"]
    r = np.einsum("vj,bjik->bvik", weights, rot)
    t = np.einsum("vj,bji->bvi", weights, trans)
    verts = np.einsum("bvik,bvk->bvi", r, v) + t
    if wrist_position is not None:
        shift = wrist_position - pos[:, 0]
        verts, pos, trans = verts + shift[:, None], pos + shift[:, None], trans + shift[:, None]
    stack = np.concatenate([pos, verts[:, hand["tip_vertex_ids"]]], 1)
    return PosedHand(verts, pos, stack[:, hand["landmark_index"]], rot, trans)
