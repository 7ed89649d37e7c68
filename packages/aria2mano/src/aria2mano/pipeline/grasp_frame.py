"""Stage ``grasp_frame``: the frame where the right hand holds the object (the paper's data pipeline).

Candidates are RGB frames with valid right-hand tracking whose landmarks all fall inside the
image, whose hand moves less than ``max_motion_m`` per frame (to the previous and to the next
tracked frame), whose fingertips lie on average within ``max_tip_mask_px`` of the object mask,
and that are within the last ``last_s`` seconds. Where the object is hidden in a frame (a hand
closed over a small object covers it), its 3-D points from the masks stage, projected into the
frame, stand in for the mask. All candidates are fitted in one batch; the
best has the lowest quality score (geometric mean of fingertip error and anatomy loss),
preferring frames without a visible left hand.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from aria2mano.fitting.mano_fit import ManoFitter
from aria2mano.io.atomic import write_json
from aria2mano.io.recording import Recording
from aria2mano.pipeline.hands import FrameHands, hands_at
from aria2mano.pipeline.images import read_png
from aria2mano.pipeline.status import Rejected, StageResult
from aria2mano.pipeline.views import PinholeView, pinhole_view

TIPS = [4, 8, 12, 16, 20]


@dataclass(frozen=True)
class GraspFrameParams:
    max_motion_m: float = 0.01
    max_tip_mask_px: float = 100.0
    last_s: float = 10.0


def candidates(
    rec: Recording, masks_dir: Path, params: GraspFrameParams, chosen_ns: int | None = None
) -> tuple[PinholeView, FrameHands, list[dict]]:
    """Frames passing the heuristics; a frame picked in review (``chosen_ns``, with a tracked
    right hand) is kept even where it fails them."""
    view = pinhole_view(rec.rgb)
    t = view.stream.timestamps_ns
    traj = rec.trajectory()
    hands = hands_at(t, rec.hand_tracking(), traj)
    poses = traj.at(t)
    right = hands.landmarks[:, 1]
    measured = [i for i in range(21) if i != 1]  # thumb CMC has no Aria partner
    points_file = masks_dir / "object_points.npy"
    object_points = np.load(points_file).astype(np.float64) if points_file.exists() else None
    out = []
    for k in np.flatnonzero(hands.tracked[:, 1]):
        strict = int(t[k]) != chosen_ns
        seconds_before_end = (t[-1] - t[k]) * 1e-9
        if strict and seconds_before_end > params.last_s:
            continue
        _, inside = view.project_world(poses[k] @ view.T_device_camera, right[k, measured])
        if strict and not inside.all():
            continue
        steps = [
            np.linalg.norm(right[j, measured] - right[k, measured], axis=-1).mean()
            for j in (k - 1, k + 1)
            if 0 <= j < len(t) and hands.tracked[j, 1]
        ]
        motion = max(steps) if steps else np.inf
        if strict and motion >= params.max_motion_m:
            continue
        mask = read_png(masks_dir / view.label / f"{t[k]}.mask.png") > 0
        tip_dist = np.inf
        T_world_camera = poses[k] @ view.T_device_camera
        tips_uv, _ = view.project_world(T_world_camera, right[k, TIPS])
        if mask.any():
            dist = ndimage.distance_transform_edt(~mask)
            ui = np.clip(np.round(tips_uv).astype(int), 0, [view.width - 1, view.height - 1])
            tip_dist = float(dist[ui[:, 1], ui[:, 0]].mean())
        elif object_points is not None and len(object_points):  # hidden: its projected points
            uv, seen = view.project_world(T_world_camera, object_points)
            if seen.any():
                tip_dist = float(np.mean(cKDTree(uv[seen]).query(tips_uv)[0]))
        if strict and tip_dist >= params.max_tip_mask_px:
            continue
        left_visible = bool(
            hands.tracked[k, 0]
            and view.project_world(poses[k] @ view.T_device_camera, hands.landmarks[k, 0, measured])[1].any()
        )
        out.append(
            {
                "timestamp_ns": int(t[k]),
                "frame_index": int(k),
                "motion_m_per_frame": float(motion),
                "tip_mask_distance_px": tip_dist,
                "seconds_before_end": float(seconds_before_end),
                "left_hand_visible": left_visible,
            }
        )
    return view, hands, out


def run_grasp_frame(
    rec: Recording,
    folder: Path,
    masks_dir: Path,
    fitter: ManoFitter,
    params: GraspFrameParams,
    *,
    chosen_ns: int | None = None,
) -> StageResult:
    if rec.hand_tracking_file is None:
        raise Rejected(
            "no_hand_tracking", "the recording has no hand tracking (recording.json hand_tracking: null)"
        )
    view, hands, cands = candidates(rec, masks_dir, params, chosen_ns)
    if not cands:
        raise Rejected("no_grasp_frame", "no frame passes the grasp-frame heuristics")
    idx = np.array([c["frame_index"] for c in cands])
    fit = fitter.fit(hands.landmarks[idx, 1], valid=hands.valid(1)[idx])
    for c, q, e, a in zip(cands, fit.quality, fit.fingertip_error_m, fit.anatomy_loss, strict=True):
        c.update(quality=float(q), fingertip_error_m=float(e), anatomy_loss=float(a))
    picked = [c for c in cands if c["timestamp_ns"] == chosen_ns]
    best = picked[0] if picked else min(cands, key=lambda c: (c["left_hand_visible"], c["quality"]))
    doc = {
        "chosen_in_review": bool(picked),
        "format": "hug.stage_status",
        "version": 1,
        "part": "grasp_frame",
        "camera": view.label,
        "hand": "right",
        **best,
        "candidates": cands,
    }
    return StageResult([write_json(folder / "grasp_frame.json", doc, sort_keys=True)])


def load_grasp_frame(folder: Path) -> dict:
    return json.loads((folder / "grasp_frame.json").read_text())
