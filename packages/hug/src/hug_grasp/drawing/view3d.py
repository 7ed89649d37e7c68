"""A 3-D picture of a prediction: the observed point cloud around the click and the predicted
hands, seen from two viewpoints beside each other (``hug predict`` writes it as view3d.png).

Each view orbits the query point q about "up" (the world's z axis when the frame has a pose,
else the normal of the support plane under the object) to an azimuth from the camera's own
heading and an elevation, and projects orthographically, 0.32 m across. Points are drawn far to
near in their own colours, then the first ``SHOWN`` hands in their rank colours: whole shaded
meshes when the hand's vertices are given (triangles far to near, Lambert-lit), else skeletons;
then q as a red cross, a 5 cm scale bar and the legend.
"""

from __future__ import annotations

from typing import cast

import cv2
import numpy as np

from hug_grasp.drawing.overlay import BONES, RANK_BGR, SHOWN, draw_legend
from hug_grasp.perception.support import support_plane

VIEWS_DEG = ((60.0, 25.0), (-60.0, 25.0))  # (azimuth from the camera's heading, elevation)
SPAN_M = 0.32
SCALE_BAR_M = 0.05


def _turn(up: np.ndarray, azimuth_deg: float, elevation_deg: float) -> np.ndarray:
    """Rows: the view's right, down and forward axes in the camera frame."""
    heading = np.array([0.0, 0.0, 1.0]) - up[2] * up  # the camera's forward, made horizontal
    if np.linalg.norm(heading) < 0.1:  # looking straight down: the image's top is "forward"
        heading = np.array([0.0, -1.0, 0.0]) - up[1] * up
    heading /= np.linalg.norm(heading)
    side = np.cross(up, heading)
    az, el = np.deg2rad(azimuth_deg), np.deg2rad(elevation_deg)
    forward = np.cos(el) * (np.cos(az) * heading + np.sin(az) * side) - np.sin(el) * up
    right = np.cross(forward, up)
    right /= np.linalg.norm(right)
    return np.stack([right, np.cross(forward, right), forward])


def _view(points, colours, hands, faces, query, turn, size: int) -> np.ndarray:
    """One viewpoint: the points, then each hand (``hands``: (N, V, 3) mesh vertices with
    ``faces``, or (N, 21, 3) landmarks when ``faces`` is None), the query and the scale bar."""
    image = np.full((size, size, 3), 245, np.uint8)
    scale = size / SPAN_M

    def pixels(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        q = (p - query) @ turn.T
        return q[..., :2] * scale + size / 2, q[..., 2]

    uv, depth = pixels(points)
    order = np.argsort(-depth)  # far first
    ij = np.round(uv[order]).astype(int)
    ok = ((ij >= 1) & (ij < size - 1)).all(1)
    ij, rgb = ij[ok], colours[order][ok]
    for du in (-1, 0, 1):  # 3 x 3 splats
        for dv in (-1, 0, 1):
            image[ij[:, 1] + dv, ij[:, 0] + du] = rgb[:, ::-1]  # BGR for cv2
    if faces is not None:
        _draw_meshes(image, [pixels(v) for v in hands], [(v - query) @ turn.T for v in hands], faces)
    else:
        for k in reversed(range(len(hands))):
            hand_uv, _ = pixels(hands[k])
            for a, b in BONES:
                ends = hand_uv[[a, b]]
                if np.isfinite(ends).all() and np.abs(ends).max() < 1e5:  # an untrained model strays
                    pa, pb = (tuple(int(c) for c in np.round(e * 16)) for e in ends)
                    cv2.line(image, pa, pb, RANK_BGR[k], 3 if k == 0 else 2, cv2.LINE_AA, shift=4)
    centre = tuple(int(c) for c in np.round(pixels(query[None])[0][0]))
    cv2.drawMarker(image, centre, (0, 0, 255), cv2.MARKER_CROSS, 14, 2, cv2.LINE_AA)
    bar = round(SCALE_BAR_M * scale)
    y = size - 14
    cv2.line(image, (10, y), (10 + bar, y), (40, 40, 40), 2)
    for x in (10, 10 + bar):
        cv2.line(image, (x, y - 5), (x, y + 5), (40, 40, 40), 2)
    label = f"{100 * SCALE_BAR_M:.0f} cm"
    cv2.putText(image, label, (16 + bar, y + 5), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (40, 40, 40), 1, cv2.LINE_AA)
    return image


def _draw_meshes(image, projected, view_vertices, faces) -> None:
    """Every hand's triangles together, far to near, each filled in its hand's colour dimmed by
    |cos| of its normal to the viewing direction (in place)."""
    polys, depths, shades = [], [], []
    for k, ((uv, z), v) in enumerate(zip(projected, view_vertices, strict=True)):
        if not (np.isfinite(uv).all() and np.abs(uv).max() < 1e5):  # an untrained model strays
            continue
        tri = v[faces]
        normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        cos = np.abs(normal[:, 2]) / np.maximum(np.linalg.norm(normal, axis=1), 1e-12)
        shade = (0.35 + 0.65 * cos)[:, None] * np.asarray(RANK_BGR[k], float)
        polys.append(np.round(uv[faces] * 16).astype(np.int32))
        depths.append(z[faces].mean(1))
        shades.append(shade)
    if not polys:
        return
    polys, depths, shades = np.concatenate(polys), np.concatenate(depths), np.concatenate(shades)
    for i in np.argsort(-depths):
        cv2.fillConvexPoly(image, polys[i], tuple(float(c) for c in shades[i]), cv2.LINE_AA, shift=4)


def points_near(
    depth: np.ndarray, rgb: np.ndarray, K: np.ndarray, query: np.ndarray, *, radius_m: float, max_points: int
) -> tuple[np.ndarray, np.ndarray]:
    """The frame's points (P, 3), camera frame, within ``radius_m`` of ``query``, and their
    colours (P, 3) uint8: at most ``max_points`` of them, a seeded random subset."""
    v, u = np.nonzero(depth > 0)
    z = depth[v, u]
    points = np.stack([(u - K[0, 2]) / K[0, 0] * z, (v - K[1, 2]) / K[1, 1] * z, z], 1)
    near = np.linalg.norm(points - query, axis=1) < radius_m
    points, colours = points[near], rgb[v[near], u[near]]
    if len(points) > max_points:
        keep = np.random.default_rng(0).choice(len(points), max_points, replace=False)
        points, colours = points[keep], colours[keep]
    return points, colours


def draw_3d_view(
    depth: np.ndarray,
    rgb: np.ndarray,
    K: np.ndarray,
    landmarks: np.ndarray,
    query: np.ndarray,
    *,
    best_first: bool = False,
    up: np.ndarray | None = None,
    size: int = 420,
    max_points: int = 20000,
    vertices: np.ndarray | None = None,
    faces: np.ndarray | None = None,
    scores: list | None = None,
) -> np.ndarray:
    """(size, 2 size, 3) RGB picture: the frame's points within SPAN_M / 2 of ``query`` and the
    first ``SHOWN`` grasps, from the two ``VIEWS_DEG``: their posed meshes when ``vertices``
    (N, V, 3) and ``faces`` (F, 3) are given, else the skeletons of the (N, 21, 3) camera-frame
    ``landmarks``. ``up`` (camera frame) defaults to the support plane's normal, toward the
    camera; ``scores`` label the legend as ``draw_overlay``'s."""
    points, colours = points_near(depth, rgb, K, query, radius_m=SPAN_M / 2, max_points=max_points)
    if up is None:
        normal, offset = support_plane(points, np.random.default_rng(0))
        up = normal if offset < 0 else -normal  # toward the camera at the origin
    up = np.asarray(up, float) / np.linalg.norm(up)
    meshes = vertices is not None and faces is not None
    hands = cast(np.ndarray, vertices if meshes else landmarks)[:SHOWN]  # vertices: when meshes
    faces = np.asarray(faces) if meshes else None
    views = [_view(points, colours, hands, faces, query, _turn(up, *view), size) for view in VIEWS_DEG]
    picture = np.concatenate(views, 1)
    for k, (azimuth, elevation) in enumerate(VIEWS_DEG):
        label = f"{azimuth:+.0f} deg from the camera, {elevation:.0f} deg up"
        cv2.putText(
            picture, label, (k * size + 8, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (60, 60, 60), 1, cv2.LINE_AA
        )
    from hug_grasp.drawing.overlay import legend_lines

    n = min(len(landmarks), SHOWN)
    ranked = "ranked best first" if best_first else "in sampling order"
    lines = legend_lines(len(landmarks), scores if best_first else None)
    legend = np.full((22 * (len(lines) + 1) + 8, 2 * size, 3), 255, np.uint8)
    draw_legend(legend, lines, f"{n} of {len(landmarks)} grasps, {ranked}; red cross: the query point")
    return cv2.cvtColor(np.concatenate([picture, legend]), cv2.COLOR_BGR2RGB)
