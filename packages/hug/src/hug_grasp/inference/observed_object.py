"""The clicked object as one depth frame sees it, completed into a solid that can be simulated.

A camera sees the front of an object, not its back or its underside. From the object's
observed points (``inference/support.object_points``: the crop's points off the support plane)
and the support plane n·x = d (normal toward the camera), the estimate is built in the
**support frame** S: z along n, the origin on the plane under the points' centroid, x and y
in the plane. In S, with v the horizontal direction from the camera to the centroid and u ⟂ v:

1. behind: the points mirrored across the vertical plane s = s_m along v, where
   s_m = max(front + width / 2, (front + back) / 2), front / back the 2nd / 98th percentile of
   the points' s = p·v and width the 2nd–98th percentile span of their u·p. A round object
   seen from the side has its axis half its width behind its front; one whose top is in view
   shows its back edge, and the middle of the seen extent is its centre;
2. below: every point (observed and mirrored) dropped onto the support (z = 0);
3. the convex hull of all of them.

A symmetric, convex object is recovered closely (a small bottle on the benchmark: 86 ml against
its 88 ml); a handle, a concavity or an object longer behind than it is wide is not. The hull is
what ``execution/verify.py`` simulates the robot's grasps on.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hug_grasp.errors import InputError

MIN_POINTS = 10  # fewer observed points: no estimate


@dataclass(frozen=True)
class ObservedObject:
    T_support_camera: np.ndarray  # (4, 4) camera frame -> support frame S (z up, table top z = 0)
    vertices_support: np.ndarray  # (V, 3) the completed convex hull's vertices in S, metres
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


def completed_points(points_support: np.ndarray, camera_support: np.ndarray) -> np.ndarray:
    """The observed points (support frame, above the plane), their mirror behind the object
    and both dropped onto the support: steps 1 and 2 of the module's docstring."""
    p = points_support[points_support[:, 2] > 0]
    v = p[:, :2].mean(0) - camera_support[:2]
    if np.linalg.norm(v) < 1e-6:  # looking straight down: nothing hidden behind
        mirrored = p[:0]
    else:
        v /= np.linalg.norm(v)
        s, across = p[:, :2] @ v, p[:, :2] @ np.array([-v[1], v[0]])
        front, back = np.percentile(s, [2, 98])
        width = float(np.subtract(*np.percentile(across, [98, 2])))
        s_mirror = max(front + width / 2, (front + back) / 2)
        mirrored = p.copy()
        mirrored[:, :2] += np.outer(2 * (s_mirror - s), v)
    solid = np.concatenate([p, mirrored])
    floor = solid.copy()
    floor[:, 2] = 0.0
    return np.concatenate([solid, floor])


def observe_object(points_camera: np.ndarray, support: tuple[np.ndarray, float]) -> ObservedObject:
    """The completed estimate of the object whose observed points (camera frame) stand on
    ``support`` (camera frame, normal toward the camera); an ``InputError`` when the points are
    too few or span no volume."""
    from scipy.spatial import ConvexHull, QhullError  # kept off hug predict's import path

    points = np.asarray(points_camera, np.float64)
    T = support_frame(*support, points) if len(points) else np.eye(4)
    inside = points @ T[:3, :3].T + T[:3, 3]
    if (inside[:, 2] > 0).sum() < MIN_POINTS:
        raise InputError(
            f"--click: {int((inside[:, 2] > 0).sum())} observed points of the object stand above its "
            f"support, expected at least {MIN_POINTS} to estimate its shape"
        )
    solid = completed_points(inside, T[:3, 3])
    try:
        hull = ConvexHull(solid)
    except QhullError as error:
        raise InputError(f"--click: the object's observed points span no volume ({error})") from None
    return ObservedObject(T, solid[hull.vertices], float(hull.volume))
