"""Gravity alignment, resting poses on the table, and table-plane fitting from depth points."""

from __future__ import annotations

import numpy as np
import trimesh

from aria2mesh.errors import InputError


def rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotation (3x3) taking unit direction a onto unit direction b."""
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    v, c = np.cross(a, b), float(a @ b)
    if c < -1 + 1e-12:  # opposite: rotate by pi about any axis orthogonal to a
        axis = np.cross(a, [1.0, 0, 0] if abs(a[0]) < 0.9 else [0, 1.0, 0])
        axis /= np.linalg.norm(axis)
        return 2 * np.outer(axis, axis) - np.eye(3)
    k = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + k + k @ k / (1 + c)


def gravity_alignment(gravity: np.ndarray) -> np.ndarray:
    """4x4 transform turning the given gravity direction into -z."""
    g = np.asarray(gravity, float)
    if g.shape != (3,) or not np.isfinite(g).all() or np.linalg.norm(g) < 1e-9:
        raise InputError(f"gravity: expected a non-zero 3-vector, got {gravity!r}")
    t = np.eye(4)
    t[:3, :3] = rotation_between(g, np.array([0.0, 0.0, -1.0]))
    return t


def resting_pose(mesh: trimesh.Trimesh, min_probability: float = 0.05) -> np.ndarray:
    """4x4 transform putting the mesh in a stable pose on z = 0, as close to upright as possible.

    Among the stable poses of the convex hull (trimesh's quasi-static analysis), take the one
    needing the least rotation from the current orientation; an object that already stands
    stably stays as it is. The result is centred on the centre of mass in x and y.
    """
    transforms, probs = trimesh.poses.compute_stable_poses(mesh.convex_hull, n_samples=1, threshold=0.0)
    candidates = [t for t, p in zip(transforms, probs, strict=True) if p >= min_probability] or [
        transforms[0]
    ]
    angles = [np.arccos(np.clip((np.trace(t[:3, :3]) - 1) / 2, -1, 1)) for t in candidates]
    best = candidates[int(np.argmin(angles))].copy()
    posed = mesh.copy()
    posed.apply_transform(best)
    com = posed.center_mass
    best[:3, 3] -= [com[0], com[1], posed.bounds[0][2]]
    return best


def fit_table_plane(
    points: np.ndarray, rng: np.random.Generator, iterations: int = 200, tol: float = 0.004
) -> tuple[np.ndarray, float]:
    """RANSAC plane (unit normal n, offset d with n.x + d = 0) through the most points (metres)."""
    if len(points) < 3:
        raise InputError("views: fewer than 3 valid depth points to fit the table plane")
    best_inliers, best = -1, (np.array([0.0, 0, 1]), 0.0)
    for _ in range(iterations):
        p = points[rng.choice(len(points), 3, replace=False)]
        n = np.cross(p[1] - p[0], p[2] - p[0])
        if np.linalg.norm(n) < 1e-12:
            continue
        n /= np.linalg.norm(n)
        d = -n @ p[0]
        inliers = int((np.abs(points @ n + d) < tol).sum())
        if inliers > best_inliers:
            best_inliers, best = inliers, (n, d)
    n, d = best
    inl = points[np.abs(points @ n + d) < tol]
    centre = inl.mean(0)  # refine by least squares on the inliers
    n = np.linalg.svd(inl - centre)[2][-1]
    return n, float(-n @ centre)
