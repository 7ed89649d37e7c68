"""A batched, differentiable MANO layer in torch.

Linear blend skinning exactly as MANO defines it (docs/conventions.md): shape blend shapes,
joint regression from the shaped template, optional pose blend shapes, forward kinematics,
skinning. Differences from smplx's implementation are only in how the work is batched:

- joints are regressed from precomputed ``J_regressor @ v_template`` and
  ``J_regressor @ shapedirs`` (16 rows instead of 778);
- the kinematic chain runs one tree level at a time (3 batched products, not 15);
- rigid transforms stay 3x4 and skinning blends 12 numbers per vertex, not 4x4 matrices, in
  chunks of hands small enough to stay in cache;
- pose blend shapes are skipped when the model's are all zero (the surrogate).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

from aria2mano.errors import InputError
from aria2mano.geometry.rotations import axis_angle_to_matrix
from aria2mano.hand.landmarks import OPENPOSE_FROM_MANO16_TIPS, TIP_VERTEX_IDS
from aria2mano.hand.model_file import ManoModel

# Joints of each depth of the MANO tree below the root (MCP/CMC, PIP/MCP, DIP/IP).
_TREE_LEVELS: tuple[tuple[int, ...], ...] = ((1, 4, 7, 10, 13), (2, 5, 8, 11, 14), (3, 6, 9, 12, 15))
# Skinning works on this many hands at a time: the (chunk, 778, 12) blended transforms then
# stay in cache, which is what bounds the speed at large batches.
_SKIN_CHUNK = 128


@dataclass
class ManoOutput:
    """Posed hand, metres, in the frame of ``global_orient``/``transl``.

    ``vertices`` (B, 778, 3); ``joints`` (B, 16, 3) in MANO order; ``landmarks`` (B, 21, 3) in
    OpenPose order; ``rotations`` (B, 16, 3, 3) global joint rotations.
    """

    vertices: torch.Tensor
    joints: torch.Tensor
    landmarks: torch.Tensor
    rotations: torch.Tensor


def as_rotation_matrices(x: torch.Tensor, count: int, name: str) -> torch.Tensor:
    """Accept (B, count, 3) / (B, 3*count) axis-angles or (B, count, 3, 3) matrices."""
    if x.ndim == 4 and x.shape[1:] == (count, 3, 3):
        return x
    if x.ndim == 3 and x.shape[1:] == (count, 3):
        return axis_angle_to_matrix(x)
    if x.ndim == 2 and x.shape[1] == 3 * count:
        return axis_angle_to_matrix(x.reshape(-1, count, 3))
    if count == 1 and x.ndim == 3 and x.shape[1:] == (3, 3):
        return x[:, None]
    raise InputError(
        f"{name}: shape {tuple(x.shape)}, expected (B, {count}, 3) axis-angles, "
        f"(B, {3 * count}) or (B, {count}, 3, 3) matrices"
    )


class ManoLayer(nn.Module):
    """MANO forward pass: (betas, global rotation, 15 finger rotations, translation) -> mesh.

    Finger rotations are local (relative to the parent joint) in MANO joint order 1..15; a zero
    rotation is the flat template hand (smplx's ``flat_hand_mean=True``). Set
    ``add_mean_pose=True`` to add the model's ``hands_mean`` as smplx does by default.
    """

    # The buffers registered in __init__ (nn.Module.__getattr__ would type them Tensor | Module).
    v_template: torch.Tensor
    shapedirs: torch.Tensor
    j_template: torch.Tensor
    j_shapedirs: torch.Tensor
    weights: torch.Tensor
    hands_mean: torch.Tensor
    posedirs: torch.Tensor  # only when use_posedirs
    faces: torch.Tensor
    parents: torch.Tensor
    level_order: torch.Tensor
    tip_ids: torch.Tensor
    tip_rows: torch.Tensor
    landmark_index: torch.Tensor

    def __init__(
        self,
        model: ManoModel,
        dtype: torch.dtype = torch.float32,
        add_mean_pose: bool = False,
        validate: bool = True,
    ) -> None:
        super().__init__()
        self.side = model.side
        self.validate = validate
        self.add_mean_pose = add_mean_pose

        def buf(name: str, array: np.ndarray) -> None:
            self.register_buffer(name, torch.as_tensor(np.ascontiguousarray(array), dtype=dtype))

        buf("v_template", model.v_template)
        buf("shapedirs", model.shapedirs.reshape(-1, 10))  # (2334, 10)
        buf("j_template", model.J_regressor @ model.v_template)  # (16, 3)
        buf("j_shapedirs", np.einsum("jv,vck->jck", model.J_regressor, model.shapedirs).reshape(-1, 10))
        buf("weights", model.weights)  # (778, 16)
        buf("hands_mean", model.hands_mean.reshape(15, 3))
        self.use_posedirs = model.has_pose_blendshapes
        if self.use_posedirs:
            buf("posedirs", model.posedirs.reshape(-1, 135).T.copy())  # (135, 2334)
        self.register_buffer("faces", torch.as_tensor(model.faces, dtype=torch.long))
        self.register_buffer("parents", torch.as_tensor(model.parents, dtype=torch.long))
        levels = [0] + [j for level in _TREE_LEVELS for j in level]
        self.register_buffer("level_order", torch.as_tensor(np.argsort(levels), dtype=torch.long))
        self.register_buffer("tip_ids", torch.as_tensor(TIP_VERTEX_IDS, dtype=torch.long))
        # Rows of the flattened (778 * 3) vertex arrays that hold the fingertip coordinates.
        tip_rows = (3 * np.asarray(TIP_VERTEX_IDS)[:, None] + np.arange(3)).ravel()
        self.register_buffer("tip_rows", torch.as_tensor(tip_rows, dtype=torch.long))
        self.register_buffer("landmark_index", torch.as_tensor(OPENPOSE_FROM_MANO16_TIPS, dtype=torch.long))

    def forward(
        self,
        betas: torch.Tensor | None = None,
        global_orient: torch.Tensor | None = None,
        finger_pose: torch.Tensor | None = None,
        transl: torch.Tensor | None = None,
        tips_only: bool = False,
    ) -> ManoOutput:
        """Pose the hand.

        Args:
            betas: (B, 10) shape coefficients; None = zeros.
            global_orient: root rotation, (B, 3) axis-angle or (B, 3, 3); None = identity.
            finger_pose: (B, 15, 3) / (B, 45) axis-angles or (B, 15, 3, 3) matrices.
            transl: (B, 3) translation in metres added to every output point.
            tips_only: skin only the five fingertip vertices (what landmarks need, for fitting);
                ``vertices`` is then (B, 5, 3).
        """
        batch = next((t.shape[0] for t in (betas, global_orient, finger_pose, transl) if t is not None), 1)
        dtype, device = self.v_template.dtype, self.v_template.device
        if betas is None:
            betas = torch.zeros(batch, 10, dtype=dtype, device=device)
        if global_orient is None:
            global_orient = torch.zeros(batch, 3, dtype=dtype, device=device)
        if finger_pose is None:
            finger_pose = torch.zeros(batch, 15, 3, dtype=dtype, device=device)
        if self.validate:
            self._check(betas, global_orient, finger_pose, transl, batch)

        if self.add_mean_pose:
            if finger_pose.ndim == 4:
                raise InputError("finger_pose: add_mean_pose needs axis-angles, not matrices")
            finger_pose = finger_pose.reshape(batch, 15, 3) + self.hands_mean
        rot_root = as_rotation_matrices(global_orient, 1, "global_orient")
        rot_local = torch.cat([rot_root, as_rotation_matrices(finger_pose, 15, "finger_pose")], 1)

        # Shape: template + blend shapes; joints through the pre-regressed shape basis.
        rows = self.tip_rows if tips_only else slice(None)
        v_template, shapedirs = self.v_template.reshape(-1)[rows], self.shapedirs[rows]
        v = (v_template.reshape(1, -1) + betas @ shapedirs.T).reshape(batch, -1, 3)
        j_rest = (self.j_template.reshape(1, -1) + betas @ self.j_shapedirs.T).reshape(batch, 16, 3)
        if self.use_posedirs:
            eye = torch.eye(3, dtype=dtype, device=device)
            pose_feature = (rot_local[:, 1:] - eye).reshape(batch, 135)
            v = v + (pose_feature @ self.posedirs[:, rows]).reshape(batch, -1, 3)

        rot_global, j_posed = self._forward_kinematics(rot_local, j_rest)

        # Skinning transform of joint j: x -> R_j x + (p_j - R_j J_j), blended per vertex.
        trans = j_posed - (rot_global @ j_rest.unsqueeze(-1)).squeeze(-1)
        rigid = torch.cat([rot_global.reshape(batch, 16, 9), trans], -1)  # (B, 16, 12)
        weights = self.weights[self.tip_ids] if tips_only else self.weights
        verts = torch.cat(
            [
                self._skin(rigid[s : s + _SKIN_CHUNK], v[s : s + _SKIN_CHUNK], weights)
                for s in range(0, batch, _SKIN_CHUNK)
            ]
        )

        if transl is not None:
            verts = verts + transl[:, None]
            j_posed = j_posed + transl[:, None]
        tips = verts if tips_only else verts[:, self.tip_ids]
        landmarks = torch.cat([j_posed, tips], 1)[:, self.landmark_index]
        return ManoOutput(vertices=verts, joints=j_posed, landmarks=landmarks, rotations=rot_global)

    @staticmethod
    def _skin(rigid: torch.Tensor, v: torch.Tensor, weights: torch.Tensor) -> torch.Tensor:
        """Blend the 3x4 joint transforms per vertex and apply them: (b, 16, 12), (b, V, 3)."""
        blended = torch.matmul(weights, rigid)  # (b, V, 12)
        r = blended[..., :9].reshape(*v.shape, 3)
        return torch.einsum("bvij,bvj->bvi", r, v) + blended[..., 9:]

    def _forward_kinematics(
        self, rot_local: torch.Tensor, j_rest: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Global rotations (B, 16, 3, 3) and positions (B, 16, 3), one tree level at a time.

        The levels are ordered so that level k+1's parents are level k, element by element.
        """
        rot = rot_local[:, :1]
        pos = j_rest[:, :1]
        rots, poss = [rot], [pos]
        prev = [0] * 5
        for level in _TREE_LEVELS:
            idx = list(level)
            bone = (j_rest[:, idx] - j_rest[:, prev]).unsqueeze(-1)
            pos = (rot @ bone).squeeze(-1) + pos
            rot = rot @ rot_local[:, idx]
            rots.append(rot)
            poss.append(pos)
            prev = idx
        order = self.level_order
        return torch.cat(rots, 1)[:, order], torch.cat(poss, 1)[:, order]

    def _check(self, betas, global_orient, finger_pose, transl, batch: int) -> None:
        if betas.ndim != 2 or betas.shape[1] != 10:
            raise InputError(f"betas: shape {tuple(betas.shape)}, expected (B, 10)")
        if transl is not None and tuple(transl.shape) != (batch, 3):
            raise InputError(f"transl: shape {tuple(transl.shape)}, expected ({batch}, 3)")
        for name, t in (
            ("betas", betas),
            ("global_orient", global_orient),
            ("finger_pose", finger_pose),
            ("transl", transl),
        ):
            if t is None:
                continue
            if t.shape[0] != batch:
                raise InputError(f"{name}: batch size {t.shape[0]}, expected {batch}")
            if not bool(torch.isfinite(t).all()):
                raise InputError(f"{name}: contains NaN or infinite values")
