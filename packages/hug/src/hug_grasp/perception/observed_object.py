"""The clicked object as one depth frame sees it, made a solid that can be simulated.

A camera sees the front of an object, not its back or its underside. From the object's
observed points (``perception/support.object_points``: the crop's points off the support plane)
and the support plane n·x = d (normal toward the camera), the estimate is built in the
**support frame** S: z along n, the origin on the plane under the points' centroid, x and y
in the plane. It is the convex hull of the observed points and of their shadows, each point
dropped onto the support (z = 0): the object as far as it is seen, standing on the table.

An object whose top is in view comes back whole; one seen from the side comes back as its
front half, and its hidden back is not guessed (why: docs/results_log.md, "`hug bench
--verify`"). The hull is what ``execution/verify.py`` and ``hug bench --verify`` simulate the
grasps on.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hug_grasp.errors import InputError

MIN_POINTS = 10  # fewer observed points: no estimate


@dataclass(frozen=True)
class ObservedObject:
    T_support_camera: np.ndarray  # (4, 4) camera frame -> support frame S (z up, table top z = 0)
    vertices_support: np.ndarray  # (V, 3) the convex hull's vertices in S, metres
    faces: np.ndarray  # (F, 3) its triangles, indices into vertices_support, wound outward
    volume_m3: float


def support_frame(normal: np.ndarray, offset: float, points: np.ndarray) -> np.ndarray:
    """T_support_camera: z along ``normal``, the origin where the centroid of ``points``
    (camera frame) drops onto the plane normal·x = offset."""
    z = np.asarray(normal, np.float64) / np.linalg.norm(normal)
    x = np.cross([0.0, 1.0, 0.0], z)
    if np.linalg.norm(x) < 1e-6:  # the camera's y axis along the normal: use its x axis instead
        x = np.cross([1.0, 0.0, 0.0], z)
    x /= np.linalg.norm(x)
    R = np.stack([x, np.cross(z, x), z])  # rows: the support frame's axes in the camera frame
    centroid = points.mean(0)
    foot = centroid - (centroid @ z - offset) * z
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, -R @ foot
    return T


def with_shadows(points_support: np.ndarray) -> np.ndarray:
    """The points above the support (support frame) and each of them dropped onto it."""
    p = points_support[points_support[:, 2] > 0]
    floor = p.copy()
    floor[:, 2] = 0.0
    return np.concatenate([p, floor])


def observe_object(points_camera: np.ndarray, support: tuple[np.ndarray, float]) -> ObservedObject:
    """The estimate of the object whose observed points (camera frame) stand on
    ``support`` (camera frame, normal toward the camera); an ``InputError`` when the points are
    too few or span no volume."""
    from scipy.spatial import ConvexHull, QhullError  # kept off hug predict's import path

    points = np.asarray(points_camera, np.float64)
    T = support_frame(*support, points) if len(points) else np.eye(4)
    inside = points @ T[:3, :3].T + T[:3, 3]
    if (inside[:, 2] > 0).sum() < MIN_POINTS:
        raise InputError(
            f"click: {int((inside[:, 2] > 0).sum())} observed points of the object stand above its "
            f"support, expected at least {MIN_POINTS} to estimate its shape",
            param="click",
        )
    solid = with_shadows(inside)
    try:
        hull = ConvexHull(solid)
    except QhullError as error:
        raise InputError(
            f"click: the object's observed points span no volume ({error})", param="click"
        ) from None
    index = np.full(len(solid), -1)
    index[hull.vertices] = np.arange(len(hull.vertices))
    faces = index[hull.simplices]
    a, b, c = (solid[hull.simplices[:, i]] for i in range(3))
    inward = (np.cross(b - a, c - a) * hull.equations[:, :3]).sum(1) < 0
    faces[inward] = faces[inward][:, ::-1]
    return ObservedObject(T, solid[hull.vertices], faces, float(hull.volume))
