"""Rotation conversions between axis-angle, 3x3 matrices and the 6D representation.

All functions are batched over leading dimensions, differentiable and work in float32 or
float64. Conventions (docs/conventions.md):

- axis-angle is a rotation vector: unit axis times angle in radians;
- the 6D representation is the first two *columns* of the matrix, ``[R[:, 0], R[:, 1]]``
  (Zhou et al. 2019), decoded by Gram-Schmidt.
"""

from __future__ import annotations

import torch


def _skew(v: torch.Tensor) -> torch.Tensor:
    """(..., 3) -> (..., 3, 3) cross-product matrices."""
    x, y, z = v.unbind(-1)
    o = torch.zeros_like(x)
    return torch.stack([o, -z, y, z, o, -x, -y, x, o], dim=-1).reshape(*v.shape[:-1], 3, 3)


def axis_angle_to_matrix(aa: torch.Tensor) -> torch.Tensor:
    """Rodrigues' formula, (..., 3) -> (..., 3, 3).

    Uses Taylor expansions of sin(t)/t and (1 - cos t)/t^2 near t = 0 so that the
    gradient stays finite at the identity.
    """
    theta2 = (aa * aa).sum(-1, keepdim=True).unsqueeze(-1)  # (..., 1, 1)
    small = theta2 < 1e-8
    safe2 = torch.where(small, torch.ones_like(theta2), theta2)
    theta = safe2.sqrt()
    a = torch.where(small, 1.0 - theta2 / 6.0, torch.sin(theta) / theta)
    b = torch.where(small, 0.5 - theta2 / 24.0, (1.0 - torch.cos(theta)) / safe2)
    k = _skew(aa)
    eye = torch.eye(3, dtype=aa.dtype, device=aa.device).expand_as(k)
    return eye + a * k + b * (k @ k)


def matrix_to_quaternion(m: torch.Tensor) -> torch.Tensor:
    """(..., 3, 3) -> (..., 4) unit quaternions (w, x, y, z) with w >= 0.

    Picks, per matrix, the best-conditioned of the four standard formulas.
    """
    m00, m11, m22 = m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]
    # Four candidate |4q_i^2| values; the largest gives a well-conditioned division.
    sq = torch.stack([1 + m00 + m11 + m22, 1 + m00 - m11 - m22, 1 - m00 + m11 - m22, 1 - m00 - m11 + m22], -1)
    r = sq.clamp_min(1e-12).sqrt()  # 2|q_i|
    d21, d12 = m[..., 2, 1], m[..., 1, 2]
    d02, d20 = m[..., 0, 2], m[..., 2, 0]
    d10, d01 = m[..., 1, 0], m[..., 0, 1]
    cands = torch.stack(
        [
            torch.stack([r[..., 0] ** 2, d21 - d12, d02 - d20, d10 - d01], -1) / (2 * r[..., 0:1]),
            torch.stack([d21 - d12, r[..., 1] ** 2, d01 + d10, d02 + d20], -1) / (2 * r[..., 1:2]),
            torch.stack([d02 - d20, d01 + d10, r[..., 2] ** 2, d12 + d21], -1) / (2 * r[..., 2:3]),
            torch.stack([d10 - d01, d02 + d20, d12 + d21, r[..., 3] ** 2], -1) / (2 * r[..., 3:4]),
        ],
        dim=-2,
    )
    best = sq.argmax(-1)
    q = torch.gather(cands, -2, best[..., None, None].expand(*best.shape, 1, 4)).squeeze(-2)
    q = q / q.norm(dim=-1, keepdim=True)
    return torch.where(q[..., :1] < 0, -q, q)


def quaternion_to_axis_angle(q: torch.Tensor) -> torch.Tensor:
    """(..., 4) quaternions (w, x, y, z) -> (..., 3) rotation vectors with angle in [0, pi]."""
    q = torch.where(q[..., :1] < 0, -q, q)
    w, xyz = q[..., :1], q[..., 1:]
    s = xyz.norm(dim=-1, keepdim=True)
    angle = 2.0 * torch.atan2(s, w)
    small = s < 1e-7
    # angle / sin(angle / 2) -> 2 + angle^2 / 12 as the angle goes to zero.
    factor = torch.where(small, 2.0 + angle * angle / 12.0, angle / torch.where(small, 1.0, s))
    return xyz * factor


def matrix_to_axis_angle(m: torch.Tensor) -> torch.Tensor:
    """(..., 3, 3) -> (..., 3) rotation vectors, stable near 0 and near pi."""
    return quaternion_to_axis_angle(matrix_to_quaternion(m))


def matrix_to_6d(m: torch.Tensor) -> torch.Tensor:
    """(..., 3, 3) -> (..., 6): the first two columns, concatenated."""
    return torch.cat([m[..., :, 0], m[..., :, 1]], dim=-1)


def rotation_6d_to_matrix(d6: torch.Tensor) -> torch.Tensor:
    """(..., 6) -> (..., 3, 3) by Gram-Schmidt on the two column vectors."""
    a1, a2 = d6[..., :3], d6[..., 3:]
    c1 = torch.nn.functional.normalize(a1, dim=-1)
    c2 = torch.nn.functional.normalize(a2 - (c1 * a2).sum(-1, keepdim=True) * c1, dim=-1)
    c3 = torch.linalg.cross(c1, c2, dim=-1)
    return torch.stack([c1, c2, c3], dim=-1)


def euler_xyz_from_matrix(m: torch.Tensor) -> torch.Tensor:
    """(..., 3, 3) -> (..., 3) angles (e0, e1, e2) with R = Rx(e0) Ry(e1) Rz(e2)."""
    e1 = torch.asin(m[..., 0, 2].clamp(-1.0, 1.0))
    e0 = torch.atan2(-m[..., 1, 2], m[..., 2, 2])
    e2 = torch.atan2(-m[..., 0, 1], m[..., 0, 0])
    return torch.stack([e0, e1, e2], dim=-1)


def matrix_from_euler_xyz(e: torch.Tensor) -> torch.Tensor:
    """(..., 3) angles -> (..., 3, 3), R = Rx(e0) Ry(e1) Rz(e2), written out in closed form."""
    c, s = torch.cos(e), torch.sin(e)
    c0, c1, c2 = c.unbind(-1)
    s0, s1, s2 = s.unbind(-1)
    rows = (
        c1 * c2,
        -c1 * s2,
        s1,
        c0 * s2 + s0 * s1 * c2,
        c0 * c2 - s0 * s1 * s2,
        -s0 * c1,
        s0 * s2 - c0 * s1 * c2,
        s0 * c2 + c0 * s1 * s2,
        c0 * c1,
    )
    return torch.stack(rows, -1).reshape(*e.shape[:-1], 3, 3)
