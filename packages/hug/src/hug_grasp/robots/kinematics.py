"""Batched forward kinematics of a robot hand, from its URDF through pytorch-kinematics.

pytorch-kinematics parses the URDF into a tree of frames (joint origins, axes, limits); its own
``forward_kinematics`` re-walks that tree with per-frame transform objects (about 80 ms for 64
configurations of the Ability hand here), so the tree is flattened once into arrays and
evaluated with a few batched matrix products per frame (well under 1 ms), in float64.
"""

from __future__ import annotations

from dataclasses import dataclass

import pytorch_kinematics as pk
import torch

from hug_grasp.errors import InputError


def axis_angle(axis: torch.Tensor, angle: torch.Tensor) -> torch.Tensor:
    """Rotation matrices (B, 3, 3) about a unit ``axis`` (3,) by ``angle`` (B,), Rodrigues."""
    k = torch.zeros(3, 3, dtype=axis.dtype)
    k[0, 1], k[0, 2], k[1, 2] = -axis[2], axis[1], -axis[0]
    k = k - k.T
    s, c = torch.sin(angle)[:, None, None], torch.cos(angle)[:, None, None]
    return torch.eye(3, dtype=axis.dtype) + s * k + (1 - c) * (k @ k)


def _matmul(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """(B, 3, 3) @ (B, 3, 3), elementwise."""
    return (a[..., :, :, None] * b[..., None, :, :]).sum(-2)


@dataclass(frozen=True)
class _Frame:
    name: str
    parent: int  # index into the frame list; -1 for the root
    origin: torch.Tensor  # (4, 4) parent link -> joint frame
    axis: torch.Tensor  # (3,)
    q_index: int  # column of the joint vector; -1 for a fixed joint


class TreeKinematics:
    """Link poses of a URDF tree as functions of its movable joints (the URDF's own order)."""

    def __init__(self, urdf_text: str, source: str = "URDF") -> None:
        try:
            chain = pk.build_chain_from_urdf(urdf_text.encode()).to(dtype=torch.float64)
        except Exception as exc:  # the parser raises many kinds on malformed XML
            raise InputError(f"{source}: not a readable URDF ({exc})") from None
        self.joint_names: list[str] = list(chain.get_joint_parameter_names())
        self.lower, self.upper = (torch.as_tensor(x, dtype=torch.float64) for x in chain.get_joint_limits())
        self.frames: list[_Frame] = []
        stack = [(chain._root, -1)]
        while stack:
            frame, parent = stack.pop()
            joint = frame.joint
            movable = joint.joint_type != "fixed"
            origin = (
                torch.eye(4, dtype=torch.float64) if joint.offset is None else joint.offset.get_matrix()[0]
            )
            self.frames.append(
                _Frame(
                    frame.name,
                    parent,
                    origin.to(torch.float64),
                    torch.as_tensor(joint.axis, dtype=torch.float64),
                    self.joint_names.index(joint.name) if movable else -1,
                )
            )
            index = len(self.frames) - 1
            stack.extend((child, index) for child in reversed(frame.children))
        self.index = {f.name: k for k, f in enumerate(self.frames)}
        self.root = self.frames[0].name
        # moves[f, j]: joint j is on the path from the root to frame f (it moves that frame).
        self.moves = torch.zeros(len(self.frames), len(self.joint_names), dtype=torch.bool)
        for k, f in enumerate(self.frames):
            if f.parent >= 0:
                self.moves[k] = self.moves[f.parent]
            if f.q_index >= 0:
                self.moves[k, f.q_index] = True
        self.joint_frame = [
            next(k for k, f in enumerate(self.frames) if f.q_index == j) for j in range(len(self.joint_names))
        ]
        self.joint_axis = (
            torch.stack([self.frames[k].axis for k in self.joint_frame])
            if self.joint_frame
            else torch.zeros(0, 3, dtype=torch.float64)
        )

    def require(self, links: list[str], source: str) -> None:
        missing = [name for name in links if name not in self.index]
        if missing:
            raise InputError(f"{source}: no link {missing[0]!r} in the description")

    def poses(self, q: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(B, n_joints) radians -> rotations (B, F, 3, 3) and origins (B, F, 3) of every link in
        the root link's frame. Products are written out elementwise: batched 4 x 4 matmuls are
        dominated by per-matrix overhead at these sizes."""
        q = q.to(torch.float64)
        b = q.shape[0]
        rots: list[torch.Tensor] = []
        origins: list[torch.Tensor] = []
        for f in self.frames:
            R, t = f.origin[:3, :3].expand(b, 3, 3), f.origin[:3, 3].expand(b, 3)
            if f.q_index >= 0:
                R = _matmul(R, axis_angle(f.axis, q[:, f.q_index]))
            if f.parent >= 0:
                Rp, tp = rots[f.parent], origins[f.parent]
                R, t = _matmul(Rp, R), (Rp * t[:, None, :]).sum(-1) + tp
            rots.append(R)
            origins.append(t)
        return torch.stack(rots, 1), torch.stack(origins, 1)

    def points_jacobian(
        self, q: torch.Tensor, links: list[str], frame: str | None = None
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Link origins (B, L, 3) and their Jacobian (B, L, 3, n_joints) in the frame of a link
        that no joint moves (default: the root). Revolute joint j moves point p by
        axis_j × (p − origin_j) per radian, for the links below it."""
        if frame is not None and bool(self.moves[self.index[frame]].any()):
            raise ValueError(f"{frame}: the reference link must not move with the joints")
        rots, origins = self.poses(q)
        p = origins[:, [self.index[name] for name in links]]
        axes = (rots[:, self.joint_frame] * self.joint_axis[None, :, None, :]).sum(-1)  # (B, n, 3)
        pivots = origins[:, self.joint_frame]
        J = torch.linalg.cross(axes[:, None], p[:, :, None] - pivots[:, None], dim=-1)  # (B, L, n, 3)
        J = J * self.moves[[self.index[name] for name in links]][None, :, :, None]
        J = J.transpose(2, 3)
        if frame is not None and frame != self.root:
            R, t = rots[:, self.index[frame]], origins[:, self.index[frame]]
            p = ((p - t[:, None])[..., :, None] * R[:, None]).sum(-2)
            J = torch.einsum("bji,bljn->blin", R, J)
        return p, J

    def points(self, q: torch.Tensor, links: list[str], frame: str | None = None) -> torch.Tensor:
        """(B, L, 3) origins of ``links`` in the frame of link ``frame`` (default: the root)."""
        rots, origins = self.poses(q)
        p = origins[:, [self.index[name] for name in links]]
        if frame is None or frame == self.root:
            return p
        R, t = rots[:, self.index[frame]], origins[:, self.index[frame]]
        return ((p - t[:, None])[..., :, None] * R[:, None]).sum(-2)  # R^T (p - t)
