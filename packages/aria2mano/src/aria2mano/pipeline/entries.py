"""Which frames of a processed recording become dataset entries, and each entry's record
(the paper's data pipeline; ``aria2mano export`` writes them, ``pipeline/export.py``).

For every accepted recording the fitted grasp (world frame) is carried into each frame before
the hand appears through the camera poses, and the paper's filters decide which frames become
entries: frame index in [20, grasp − 10), the annotation frame dropped, ≥ 60 % confident depth,
an object mask with at least one grasp landmark on it, ≥ 5 grasp landmarks in the image, no
tracked hand in the image. RGB frames are cropped to 75 % of the width without the top 25 %;
every view is resized to 224 x 224 (depth and mask by nearest neighbour).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from scipy import ndimage

from aria2mano.errors import InputError
from aria2mano.hand.canonical import CanonicalHand
from aria2mano.io.recording import read_recording
from aria2mano.pipeline.fit import load_fit
from aria2mano.pipeline.hands import hands_at
from aria2mano.pipeline.images import read_depth, read_png
from aria2mano.pipeline.recovered import not_exportable
from aria2mano.pipeline.views import VIEW_LABELS, PinholeView, pinhole_view


@dataclass(frozen=True)
class ExportParams:
    min_frame_index: int = 20
    frames_before_grasp: int = 10
    min_confident_depth: float = 0.6
    min_landmarks_in_image: int = 5
    rgb_crop_width: float = 0.75
    rgb_crop_top_drop: float = 0.25
    include_gray: bool = True
    include_pending: bool = False
    image_size: int = 224
    shard_entries: int = 1000
    seed: int = 0


@dataclass
class Entry:
    key: str
    kind: str
    image: np.ndarray
    depth: np.ndarray
    mask: np.ndarray
    record: dict


def crop_window(kind: str, width: int, height: int, p: ExportParams) -> tuple[int, int, int, int]:
    """(x0, y0, w, h) of the window that becomes the 224 image."""
    if kind != "rgb":
        return 0, 0, width, height
    w = round(width * p.rgb_crop_width)
    y0 = round(height * p.rgb_crop_top_drop)
    return (width - w) // 2, y0, w, height - y0


def _grasp_in_camera(grasp: dict, T_camera_world: np.ndarray) -> dict:
    R, t = T_camera_world[:3, :3], T_camera_world[:3, 3]
    return {
        "wrist_position": (R @ grasp["wrist_position"] + t).tolist(),
        "wrist_rotation": (R @ grasp["wrist_rotation"]).tolist(),
        "finger_rotations": grasp["finger_rotations"].tolist(),
        "landmarks": (grasp["landmarks"] @ R.T + t).tolist(),
    }


def recording_entries(work: Path, hand: CanonicalHand, p: ExportParams) -> tuple[list[Entry], str]:
    """The entries of one processed recording, or ([], reason) when it is not exported."""
    why = not_exportable(work, p.include_pending)
    if why:
        return [], why
    source = json.loads((work / "source.json").read_text())
    rec = read_recording(source["recording"])
    fit_doc, fit = load_fit(work / "mano_fit")
    if fit_doc["hand_checksum"] != hand.checksum:
        raise InputError(
            f"{work}: fitted with hand {fit_doc['hand_checksum'][:12]}, exporting {hand.checksum[:12]}"
        )
    t_grasp = fit_doc["grasp_timestamp_ns"]
    row = list(fit["view_id"]).index("grasp")
    grasp = {
        k: fit[k][row].astype(np.float64)
        for k in ("wrist_position", "wrist_rotation", "finger_rotations", "landmarks")
    }
    prompts = json.loads((work / "prompts" / "prompts.json").read_text())["points"]
    annotated = {(q["camera"], q["timestamp_ns"]) for q in prompts}
    traj, tracking = rec.trajectory(), rec.hand_tracking()
    grasp_index = int(np.argmin(np.abs(rec.rgb.timestamps_ns - t_grasp)))
    labels = [
        label for label in VIEW_LABELS if label in rec.cameras and (p.include_gray or label == "camera-rgb")
    ]
    entries = []
    for label in labels:
        view = pinhole_view(rec.cameras[label])
        t_all = view.stream.timestamps_ns
        frames = [
            k
            for k in range(len(t_all))
            if p.min_frame_index <= k < grasp_index - p.frames_before_grasp
            and (label, int(t_all[k])) not in annotated
        ]
        if not frames:
            continue
        t = t_all[frames]
        poses = traj.at(t) @ view.T_device_camera
        hands = hands_at(t, tracking, traj)
        for j, k in enumerate(frames):
            entry = _entry(
                rec, view, work, int(k), int(t[j]), poses[j], hands.landmarks[j], grasp, t_grasp, hand, p
            )
            if entry is not None:
                entries.append(entry)
    return entries, "" if entries else "no frame passed the filters"


def _entry(
    rec,
    view: PinholeView,
    work: Path,
    k: int,
    t_ns: int,
    T_world_camera: np.ndarray,
    hands: np.ndarray,
    grasp: dict,
    t_grasp: int,
    hand: CanonicalHand,
    p: ExportParams,
) -> Entry | None:
    T_camera_world = np.linalg.inv(T_world_camera)
    for side in range(2):  # no tracked hand in view: the frame must show the object alone
        present = np.isfinite(hands[side]).all(-1)
        if present.any() and view.project_world(T_world_camera, hands[side][present])[1].any():
            return None
    kind = "rgb" if view.label == "camera-rgb" else "gray"
    x0, y0, w, h = crop_window(kind, view.width, view.height, p)
    mask = read_png(work / "masks" / view.label / f"{t_ns}.mask.png")[y0 : y0 + h, x0 : x0 + w] > 0
    depth = read_depth(work / "depth" / view.label / f"{t_ns}.depth.png")[y0 : y0 + h, x0 : x0 + w]
    if not mask.any() or (depth > 0).mean() < p.min_confident_depth:
        return None
    uv, inside = view.project_world(T_world_camera, grasp["landmarks"])
    uv = uv - [x0, y0]
    inside &= (uv[:, 0] >= 0) & (uv[:, 1] >= 0) & (uv[:, 0] <= w - 1) & (uv[:, 1] <= h - 1)
    if inside.sum() < p.min_landmarks_in_image:
        return None
    ui = np.round(uv[inside]).astype(int)
    if not mask[ui[:, 1], ui[:, 0]].any():
        return None
    size = p.image_size
    image = view.image(k)[y0 : y0 + h, x0 : x0 + w]
    image = cv2.resize(image, (size, size), interpolation=cv2.INTER_AREA)
    depth = cv2.resize(depth, (size, size), interpolation=cv2.INTER_NEAREST)
    mask = cv2.resize(mask.astype(np.uint8) * 255, (size, size), interpolation=cv2.INTER_NEAREST)
    if not mask.any():
        return None
    sx, sy = size / w, size / h
    K = view.K.copy()
    K[0, 2] -= x0
    K[1, 2] -= y0
    K = np.diag([sx, sy, 1.0]) @ K
    K[0, 2] += (sx - 1) / 2  # pixel centres: (0, 0) is the centre of the top-left pixel
    K[1, 2] += (sy - 1) / 2
    inner = ndimage.distance_transform_edt(mask > 0)
    cv_, cu = np.unravel_index(int(np.argmax(inner)), inner.shape)
    key = f"{rec.id}__{view.label}__{t_ns}"
    record = {
        "format": "hug.dataset_entry",
        "version": 1,
        "key": key,
        "recording": rec.id,
        "camera": view.label,
        "camera_kind": kind,
        "location": rec.location,
        "timestamp_ns": t_ns,
        "frame_index": k,
        "grasp_timestamp_ns": int(t_grasp),
        "width": size,
        "height": size,
        "K": K.tolist(),
        "crop": {
            "x0": x0,
            "y0": y0,
            "w": w,
            "h": h,
            "source_K": view.K.tolist(),
            "source_width": view.width,
            "source_height": view.height,
        },
        "T_world_camera": T_world_camera.tolist(),
        "click": [int(cu), int(cv_)],
        "grasp": _grasp_in_camera(grasp, T_camera_world),
        "hand_checksum": hand.checksum,
        "side": hand.header["side"],
        "quality": {
            "confident_depth_fraction": float((depth > 0).mean()),
            "landmarks_in_image": int(inside.sum()),
        },
        "rank_key": hashlib.sha256(key.encode()).hexdigest(),
    }
    return Entry(key, kind, image, depth, mask, record)
