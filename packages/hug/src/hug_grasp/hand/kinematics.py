"""Posing the canonical hand (hand.npz) in torch: the 21 landmarks of a grasp, differentiably.

MANO's forward pass restricted to what landmarks need (docs/formats.md §2 "Posing"): the 16
joints by forward kinematics from the rest joints, and the five fingertip vertices by linear
blend skinning (with the pose blend shapes when the file has them). Landmarks come out in
OpenPose order through the file's ``landmark_index``. ``decode_state`` turns the model's 99-d
grasp state (``data/grasp_state.py``, which decodes it in NumPy) into the rotations posed here.
"""

from __future__ import annotations

from typing import cast

import torch
from torch import nn

from hug_grasp.geometry.rotations import rotation_6d_to_matrix
from hug_grasp.hand.posing import TREE_LEVELS
from hug_grasp.io.canonical_hand import CanonicalHand


def decode_state(state: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(B, 99) states -> wrist translation from the query point (B, 3), wrist rotation
    (B, 3, 3) and finger rotations (B, 15, 3, 3): ``grasp_state.decode``, differentiably."""
    return (
        state[:, :3],
        rotation_6d_to_matrix(state[:, 3:9]),
        rotation_6d_to_matrix(state[:, 9:].reshape(-1, 15, 6)),
    )


class HandKinematics(nn.Module):
    """(wrist position, wrist rotation, 15 local finger rotations) -> (B, 21, 3) landmarks."""

    rest_joints: torch.Tensor  # buffers
    tip_rest: torch.Tensor
    tip_weights: torch.Tensor
    landmark_index: torch.Tensor
    tip_posedirs: torch.Tensor  # with use_posedirs

    def __init__(self, hand: CanonicalHand, dtype: torch.dtype = torch.float32) -> None:
        super().__init__()
        tips = torch.as_tensor(hand["tip_vertex_ids"], dtype=torch.long)
        self.register_buffer("rest_joints", torch.as_tensor(hand["rest_joints"], dtype=dtype))
        self.register_buffer("tip_rest", torch.as_tensor(hand["rest_vertices"], dtype=dtype)[tips])
        self.register_buffer("tip_weights", torch.as_tensor(hand["lbs_weights"], dtype=dtype)[tips])
        self.register_buffer("landmark_index", torch.as_tensor(hand["landmark_index"], dtype=torch.long))
        self.parents = [int(p) for p in hand["parents"]]
        self.use_posedirs = "posedirs" in hand.arrays
        if self.use_posedirs:  # (778, 3, 135) -> the tips' rows, (5 * 3, 135)
            self.register_buffer(
                "tip_posedirs", torch.as_tensor(hand["posedirs"], dtype=dtype)[tips].reshape(15, 135)
            )

    def forward(
        self, wrist_position: torch.Tensor, wrist_rotation: torch.Tensor, finger_rotations: torch.Tensor
    ) -> torch.Tensor:
        """(B, 3) metres, (B, 3, 3), (B, 15, 3, 3) -> (B, 21, 3) landmarks, same frame."""
        b = len(wrist_position)
        j = self.rest_joints
        # Filled in tree order below, each joint after its parent.
        rot = cast("list[torch.Tensor]", [wrist_rotation] + [None] * 15)
        pos = cast("list[torch.Tensor]", [wrist_position] + [None] * 15)
        for level in TREE_LEVELS:
            for k in level:
                p = self.parents[k]
                rot[k] = rot[p] @ finger_rotations[:, k - 1]
                pos[k] = pos[p] + (rot[p] @ (j[k] - j[p]))
        R = torch.stack(rot, 1)  # (B, 16, 3, 3)
        P = torch.stack(pos, 1)  # (B, 16, 3)
        trans = P - (R @ j[:, :, None]).squeeze(-1)  # joint k maps rest x to R_k x + trans_k
        v = self.tip_rest.expand(b, 5, 3)
        if self.use_posedirs:
            feature = (finger_rotations - torch.eye(3, dtype=R.dtype, device=R.device)).reshape(b, 135)
            v = v + (feature @ self.tip_posedirs.T).reshape(b, 5, 3)
        Rb = torch.einsum("vj,bjik->bvik", self.tip_weights, R)
        tb = torch.einsum("vj,bji->bvi", self.tip_weights, trans)
        tips = torch.einsum("bvik,bvk->bvi", Rb, v) + tb
        return torch.cat([P, tips], 1)[:, self.landmark_index]
