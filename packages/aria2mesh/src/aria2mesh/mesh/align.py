"""Gravity alignment, resting poses on the table, and table-plane fitting from depth points."""

from __future__ import annotations

import numpy as np
import trimesh
from scipy.spatial import ConvexHull, QhullError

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


def tipping_angle(hull_vertices: np.ndarray, com: np.ndarray) -> float:
    """Radians a body must tilt before its centre of mass leaves the support polygon, when its
    convex hull rests on its lowest points (0 when it is supported by less than an area)."""
    bottom = hull_vertices[:, 2].min()
    support = hull_vertices[hull_vertices[:, 2] < bottom + 1e-5][:, :2]
    if len(support) < 3:
        return 0.0
    try:
        polygon = support[ConvexHull(support).vertices]  # counter-clockwise
    except QhullError:  # collinear support: an edge, not an area
        return 0.0
    edges = np.roll(polygon, -1, axis=0) - polygon
    normals = np.stack([edges[:, 1], -edges[:, 0]], 1) / np.linalg.norm(edges, axis=1, keepdims=True)
    margin = float(np.min(((polygon - com[:2]) * normals).sum(1)))  # > 0 inside
    return float(np.arctan2(max(margin, 0.0), max(float(com[2] - bottom), 1e-9)))


def resting_pose(mesh: trimesh.Trimesh, min_tipping_deg: float = 8.0) -> np.ndarray:
    """4x4 transform putting the mesh in a stable pose on z = 0, as close to upright as possible.

    An object that already stands with a tipping angle of at least ``min_tipping_deg`` stays as it
    is. Otherwise the candidates are the stable poses of trimesh's quasi-static analysis: the one
    needing the least rotation among those stable enough, or else the most stable one. The result
    is centred on the centre of mass in x and y, with the lowest point on z = 0.
    """
    hull = np.asarray(mesh.convex_hull.vertices)
    com = np.asarray(mesh.center_mass)
    threshold = np.deg2rad(min_tipping_deg)
    best = np.eye(4)
    if tipping_angle(hull, com) < threshold:
        transforms, _ = trimesh.poses.compute_stable_poses(mesh, n_samples=1, threshold=0.0)
        rated = []
        for t in transforms:
            angle = tipping_angle(hull @ t[:3, :3].T + t[:3, 3], t[:3, :3] @ com + t[:3, 3])
            rotation = np.arccos(np.clip((np.trace(t[:3, :3]) - 1) / 2, -1, 1))
            rated.append((t, angle, rotation))
        stable = [r for r in rated if r[1] >= threshold]
        best = (min(stable, key=lambda r: r[2]) if stable else max(rated, key=lambda r: r[1]))[0].copy()
    moved_hull = hull @ best[:3, :3].T + best[:3, 3]
    moved_com = best[:3, :3] @ com + best[:3, 3]
    best[:3, 3] -= [moved_com[0], moved_com[1], moved_hull[:, 2].min()]
    return best


def fit_table_plane(
    points: np.ndarray, rng: np.random.Generator, iterations: int = 200, tol: float = 0.004
) -> tuple[np.ndarray, float]:
    """RANSAC plane (unit normal n, offset d with n.x + d = 0) through the most points (metres)."""
    if len(points) < 3:
        raise InputError("views: fewer than 3 valid depth points to fit the table plane")
    if len(points) > 20000:
        points = points[rng.choice(len(points), 20000, replace=False)]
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
    n = np.linalg.svd(inl - centre, full_matrices=False)[2][-1]
    return n, float(-n @ centre)
