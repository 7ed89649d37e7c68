"""What ``hug predict`` writes: the grasps file, a JSON summary and the overlay picture.

OUT/grasps.grasps.npz   hug.grasps (camera frame, T_world_camera from the frame)
OUT/prediction.json     hug.prediction (io/prediction.py): inputs, per-grasp scores and distances, timings
OUT/overlay.png         the hands drawn on the image (best first when ranked)
OUT/view3d.png          the hands with the observed point cloud, from two viewpoints
OUT/scene.glb           the best hands' meshes and the observed points, for any 3-D viewer
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from hug_grasp.drawing.overlay import RANK_RGB, SHOWN, draw_overlay
from hug_grasp.drawing.view3d import draw_3d_view, points_near
from hug_grasp.hand.posing import HandPosing
from hug_grasp.io.atomic import atomic_path
from hug_grasp.io.canonical_hand import CanonicalHand
from hug_grasp.io.glb import CAMERA_TO_GLTF, Z_UP_TO_GLTF, GlbMesh, GlbPoints, write_glb
from hug_grasp.io.grasps import write_grasps
from hug_grasp.io.prediction import write_prediction
from hug_grasp.io.rgbd_frame import RgbdFrame
from hug_grasp.prediction.frame import Prediction

# The .glb's hands: the pictures' (first SHOWN, in their rank colours); the points within 0.3 m.
GLB_HANDS = tuple((*rgb, 1.0) for rgb in RANK_RGB[:SHOWN])
GLB_RADIUS_M, GLB_MAX_POINTS = 0.3, 40000


def save_prediction(
    out: Path, prediction: Prediction, frame: RgbdFrame, meta: dict, *, hand: CanonicalHand | None = None
) -> dict:
    """Write the files atomically (scene.glb only with the grasps' ``hand``); returns the summary."""
    out.mkdir(parents=True, exist_ok=True)
    g = prediction.grasps
    write_grasps(out / "grasps.grasps.npz", g, seed=meta.get("seed"), source="hug predict")
    distance = np.linalg.norm(g.wrist_position - prediction.query_point, axis=1)
    rows = []
    for k in range(len(g)):
        row = {
            "index": k,
            "wrist_position_m": g.wrist_position[k].round(5).tolist(),
            "wrist_to_query_m": round(float(distance[k]), 5),
        }
        if prediction.scores is not None:
            row |= prediction.scores[k].to_json()
        rows.append(row)
    summary = write_prediction(
        out / "prediction.json",
        frame=frame.path,
        click=prediction.click,
        object_id=None if g.object_id is None else str(g.object_id[0]),
        query_point_m=prediction.query_point.round(5).tolist(),
        ranked=prediction.scores is not None,
        meta=meta,
        timing_s=prediction.timing_s,
        grasps=rows,
    )
    picture = draw_overlay(
        frame.rgb,
        frame.K,
        g.landmarks,
        prediction.click,
        best_first=prediction.scores is not None,
        scores=prediction.scores,
    )
    _write_png(out / "overlay.png", picture)
    best_first = prediction.scores is not None
    up = None if frame.T_world_camera is None else frame.T_world_camera[2, :3]  # world z, camera frame
    posed = {}
    if hand is not None:  # the shown hands as meshes
        posing = HandPosing(hand)
        n = min(len(g), SHOWN)
        posed = {
            "vertices": posing.vertices(g.wrist_position[:n], g.wrist_rotation[:n], g.finger_rotations[:n]),
            "faces": posing.faces,
        }
    view = draw_3d_view(
        frame.depth,
        frame.rgb,
        frame.K,
        g.landmarks,
        prediction.query_point,
        best_first=best_first,
        up=up,
        scores=prediction.scores,
        **posed,
    )
    _write_png(out / "view3d.png", view)
    if hand is not None:
        write_scene_glb(out / "scene.glb", prediction, frame, hand)
    return summary


def write_scene_glb(path: Path, prediction: Prediction, frame: RgbdFrame, hand: CanonicalHand) -> Path:
    """The first three grasps' posed hand meshes (best first when ranked) and the frame's points
    near the query, in the world frame (z up) when the frame has a pose, else the camera's."""
    g = prediction.grasps
    posing = HandPosing(hand)
    n = min(len(g), len(GLB_HANDS))
    vertices = posing.vertices(g.wrist_position[:n], g.wrist_rotation[:n], g.finger_rotations[:n])
    best = "_best" if prediction.scores is not None else ""  # ranked: hand_1_best, hand_2, hand_3
    items: list = [
        GlbMesh(f"hand_{k + 1}{best if k == 0 else ''}", vertices[k], posing.faces, GLB_HANDS[k])
        for k in range(n)
    ]
    points, colours = points_near(
        frame.depth,
        frame.rgb,
        frame.K,
        prediction.query_point,
        radius_m=GLB_RADIUS_M,
        max_points=GLB_MAX_POINTS,
    )
    if len(points):
        items.append(GlbPoints("observed_points", points, colours / 255.0))
    T = frame.T_world_camera
    matrix = CAMERA_TO_GLTF if T is None else Z_UP_TO_GLTF @ np.asarray(T, np.float64)
    return write_glb(path, items, matrix=matrix)


def _write_png(path: Path, rgb: np.ndarray) -> None:
    with atomic_path(path) as tmp:
        if not cv2.imwrite(str(tmp), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)):
            raise OSError(f"{path}: could not write")
