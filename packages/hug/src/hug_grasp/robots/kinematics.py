"""Batched forward kinematics of a robot hand, from its URDF, in numpy float64.

pytorch-kinematics parses the URDF into a tree of frames (joint origins, axes, limits). Its own
``forward_kinematics`` re-walks that tree with per-frame transform objects (about 80 ms for 64
configurations of the Ability hand here), so the tree is flattened once into arrays grouped by
depth, and each depth is evaluated for all its frames and all configurations at once: a hand
costs a few numpy operations per level (six for WUJI), whatever its number of frames or the
batch size. One configuration takes tens of microseconds, which is what a per-grasp retargeting
call needs.

For a frame f with parent p, joint angle θ about unit axis a and fixed origin (R₀, t₀):

    R_f = R_p · R₀ · Rot(a, θ),      t_f = R_p · t₀ + t_p,      Rot(a, θ) = I + sin θ K + (1 − cos θ) K²

with K the cross-product matrix of a (Rodrigues; fixed joints have K = 0).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import cast

import numpy as np
import pytorch_kinematics as pk
import torch

from hug_grasp.errors import InputError

EYE3 = np.eye(3)
_NEXT, _PREV = [1, 2, 0], [2, 0, 1]


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b over the last axis (broadcasting), without ``np.cross``'s per-call set-up."""
    return a[..., _NEXT] * b[..., _PREV] - a[..., _PREV] * b[..., _NEXT]


def cross_matrix(axis: np.ndarray) -> np.ndarray:
    """K with K v = axis × v."""
    x, y, z = axis
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


@dataclass(frozen=True)
class _Frame:
    name: str
    parent: int  # index into the frame list; -1 for the root
    origin: np.ndarray  # (4, 4) parent link -> joint frame
    axis: np.ndarray  # (3,)
    q_index: int  # column of the joint vector; -1 for a fixed joint


@dataclass(frozen=True)
class _Level:
    """The frames at one depth of the tree, as arrays."""

    frames: np.ndarray  # (m,) frame indices
    parents: np.ndarray  # (m,) their parents' indices
    R0: np.ndarray  # (m, 3, 3) origin rotations
    t0: np.ndarray  # (m, 3, 1) origin translations
    K: np.ndarray  # (m, 3, 3) axis cross matrices (0 for fixed joints)
    K2: np.ndarray  # (m, 3, 3) K @ K
    columns: np.ndarray  # (m,) joint column; fixed joints read an always-zero column


class TreeKinematics:
    """Link poses of a URDF tree as functions of its movable joints (the URDF's own order)."""

    def __init__(self, urdf_text: str, source: str = "URDF") -> None:
        try:
            chain = pk.build_chain_from_urdf(urdf_text.encode()).to(dtype=torch.float64)
        except Exception as exc:  # the parser raises many kinds on malformed XML
            raise InputError(f"{source}: not a readable URDF ({exc})") from None
        self.joint_names: list[str] = list(chain.get_joint_parameter_names())
        self.lower, self.upper = (np.asarray(x, np.float64) for x in chain.get_joint_limits())
        self.frames: list[_Frame] = []
        stack = [(chain._root, -1)]
        while stack:
            frame, parent = stack.pop()
            joint = frame.joint
            movable = joint.joint_type != "fixed"
            origin = np.eye(4) if joint.offset is None else joint.offset.get_matrix()[0].numpy()
            self.frames.append(
                _Frame(
                    frame.name,
                    parent,
                    np.asarray(origin, np.float64),
                    np.asarray(joint.axis, np.float64),
                    self.joint_names.index(cast(str, joint.name)) if movable else -1,  # movable: named
                )
            )
            index = len(self.frames) - 1
            stack.extend((child, index) for child in reversed(frame.children))
        self.index = {f.name: k for k, f in enumerate(self.frames)}
        self.root = self.frames[0].name
        n = len(self.joint_names)
        # moves[f, j]: joint j is on the path from the root to frame f (it moves that frame).
        self.moves = np.zeros((len(self.frames), n), bool)
        depth = np.zeros(len(self.frames), int)
        for k, f in enumerate(self.frames):
            if f.parent >= 0:
                self.moves[k] = self.moves[f.parent]
                depth[k] = depth[f.parent] + 1
            if f.q_index >= 0:
                self.moves[k, f.q_index] = True
        self.levels = [self._level(np.flatnonzero(depth == d), n) for d in range(depth.max() + 1)]
        self.joint_frame = [next(k for k, f in enumerate(self.frames) if f.q_index == j) for j in range(n)]
        self.joint_axis = np.array([self.frames[k].axis for k in self.joint_frame]).reshape(n, 3)

    def _level(self, frames: np.ndarray, n: int) -> _Level:
        chosen = [self.frames[k] for k in frames]
        K = np.array([cross_matrix(f.axis) if f.q_index >= 0 else np.zeros((3, 3)) for f in chosen])
        return _Level(
            frames,
            np.array([f.parent for f in chosen]),
            np.array([f.origin[:3, :3] for f in chosen]),
            np.array([f.origin[:3, 3:] for f in chosen]),
            K,
            K @ K,
            np.array([f.q_index if f.q_index >= 0 else n for f in chosen]),
        )

    def require(self, links: list[str], source: str) -> None:
        missing = [name for name in links if name not in self.index]
        if missing:
            raise InputError(f"{source}: no link {missing[0]!r} in the description")

    def poses(self, q) -> tuple[np.ndarray, np.ndarray]:
        """(B, n_joints) radians -> rotations (B, F, 3, 3) and origins (B, F, 3) of every link in
        the root link's frame."""
        q = np.asarray(q, np.float64)
        b, n_frames = q.shape[0], len(self.frames)
        angles = np.concatenate([q, np.zeros((b, 1))], 1)  # the last column: fixed joints
        R = np.empty((b, n_frames, 3, 3))
        t = np.empty((b, n_frames, 3, 1))
        for level in self.levels:
            a = angles[:, level.columns, None, None]
            local = level.R0 @ (EYE3 + np.sin(a) * level.K + (1 - np.cos(a)) * level.K2)
            if level.parents[0] < 0:  # the root
                R[:, level.frames], t[:, level.frames] = local, level.t0
                continue
            Rp = R[:, level.parents]
            R[:, level.frames] = Rp @ local
            t[:, level.frames] = Rp @ level.t0 + t[:, level.parents]
        return R, t[..., 0]

    def points_jacobian(self, q, links: list[str], frame: str | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Link origins (B, L, 3) and their Jacobian (B, L, 3, n_joints) in the frame of a link
        that no joint moves (default: the root). Revolute joint j moves point p by
        axis_j × (p − origin_j) per radian, for the links below it."""
        if frame is not None and bool(self.moves[self.index[frame]].any()):
            raise ValueError(f"{frame}: the reference link must not move with the joints")
        rots, origins = self.poses(q)
        chosen = [self.index[name] for name in links]
        p = origins[:, chosen]
        axes = (rots[:, self.joint_frame] @ self.joint_axis[:, :, None])[..., 0]  # (B, n, 3)
        lever = p[:, :, None] - origins[:, None, self.joint_frame]  # (B, L, n, 3)
        J = cross(axes[:, None], lever) * self.moves[chosen][None, :, :, None]
        J = J.transpose(0, 1, 3, 2)
        if frame is not None and frame != self.root:
            Rt = rots[:, self.index[frame]].transpose(0, 2, 1)  # (B, 3, 3): root -> frame
            p = (p - origins[:, None, self.index[frame]]) @ Rt.transpose(0, 2, 1)
            J = Rt[:, None] @ J
        return p, J

    def points(self, q, links: list[str], frame: str | None = None) -> np.ndarray:
        """(B, L, 3) origins of ``links`` in the frame of link ``frame`` (default: the root)."""
        rots, origins = self.poses(q)
        p = origins[:, [self.index[name] for name in links]]
        if frame is None or frame == self.root:
            return p
        R, t = rots[:, self.index[frame]], origins[:, self.index[frame]]
        return (p - t[:, None]) @ R  # R^T (p - t), row vectors
