"""What ``hug predict`` writes: the grasps file, a JSON summary and the overlay picture.

OUT/grasps.grasps.npz   hug.grasps (camera frame, T_world_camera from the frame)
OUT/prediction.json     hug.prediction (io/prediction.py): inputs, per-grasp scores and distances, timings
OUT/overlay.png         the hands drawn on the image (best first when ranked)
OUT/view3d.png          the hands with the observed point cloud, from two viewpoints
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from hug_grasp.inference.frame import Prediction
from hug_grasp.inference.overlay import draw_overlay
from hug_grasp.inference.view3d import draw_3d_view
from hug_grasp.io.atomic import atomic_path
from hug_grasp.io.grasps import write_grasps
from hug_grasp.io.prediction import write_prediction
from hug_grasp.io.rgbd_frame import RgbdFrame


def save_prediction(out: Path, prediction: Prediction, frame: RgbdFrame, meta: dict) -> dict:
    """Write the four files atomically; returns the summary."""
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
        frame.rgb, frame.K, g.landmarks, prediction.click, best_first=prediction.scores is not None
    )
    _write_png(out / "overlay.png", picture)
    best_first = prediction.scores is not None
    up = None if frame.T_world_camera is None else frame.T_world_camera[2, :3]  # world z, camera frame
    view = draw_3d_view(
        frame.depth, frame.rgb, frame.K, g.landmarks, prediction.query_point, best_first=best_first, up=up
    )
    _write_png(out / "view3d.png", view)
    return summary


def _write_png(path: Path, rgb: np.ndarray) -> None:
    with atomic_path(path) as tmp:
        if not cv2.imwrite(str(tmp), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)):
            raise OSError(f"{path}: could not write")
