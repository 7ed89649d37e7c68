"""One processed frame as an RGB-D frame for ``hug predict`` (``hug.rgbd_frame`` v1, formats §9a).

The frame is the undistorted pinhole view of a camera (RGB, or gray repeated to three
channels), its stereo depth from the depth stage (metres, 0 where unconfident), the view's K and
the camera pose in the recording's world frame at that time. The recording's prompt click on
that frame, mapped from raw pixels through the camera model into the view, becomes the header's
``clicks`` entry named after the recording's object ("object" when it has no id), so
``hug predict --object`` can take it.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from aria2mano.errors import InputError
from aria2mano.io.atomic import atomic_path
from aria2mano.io.recording import read_recording
from aria2mano.pipeline.images import read_depth
from aria2mano.pipeline.views import pinhole_view


def export_frame(work: Path, out: Path, camera: str = "camera-rgb", index: int | None = None) -> Path:
    """Write frame ``index`` of ``camera`` (default: the prompted frame, else the middle one)."""
    work = Path(work)
    try:
        source = json.loads((work / "source.json").read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise InputError(
            f"{work}: not a processed recording (run 'aria2mano process' first; {exc})"
        ) from None
    rec = read_recording(source["recording"])
    if camera not in rec.cameras:
        raise InputError(f"camera {camera}: not one of {', '.join(rec.cameras)}", param="camera")
    view = pinhole_view(rec.cameras[camera])
    stamps = view.stream.timestamps_ns
    prompts_file = work / "prompts" / "prompts.json"
    prompts = json.loads(prompts_file.read_text())["points"] if prompts_file.exists() else []
    prompts = [p for p in prompts if p["camera"] == camera and p.get("positive", True)]
    if index is None:
        index = int(np.searchsorted(stamps, prompts[0]["timestamp_ns"])) if prompts else len(stamps) // 2
    if not 0 <= index < len(stamps):
        raise InputError(f"index {index}: {camera} has frames 0..{len(stamps) - 1}", param="index")
    t = int(stamps[index])
    depth_file = work / "depth" / camera / f"{t}.depth.png"
    if not depth_file.exists():
        raise InputError(f"{depth_file}: no depth for this frame (the depth stage covers it?)")
    image = view.image(index)
    rgb = image if image.ndim == 3 else np.repeat(image[..., None], 3, -1)
    T_world_camera = rec.trajectory().at(np.array([t]))[0] @ view.T_device_camera
    name = (json.loads(prompts_file.read_text()).get("object_id") if prompts else None) or "object"
    here = [p for p in prompts if p["timestamp_ns"] == t]  # one object per recording: its first click
    # Prompts are raw (distorted) pixels; the frame is the undistorted view.
    clicks = (
        {name: [round(float(c)) for c in view.from_raw([[here[0]["u"], here[0]["v"]]])[0]]} if here else {}
    )
    header = {
        "format": "hug.rgbd_frame",
        "version": 1,
        "scene": rec.id,
        "clicks": clicks,
        "camera": camera,
        "timestamp_ns": t,
    }
    arrays = {
        "rgb": np.ascontiguousarray(rgb, np.uint8),
        "depth": read_depth(depth_file).astype(np.float32),
        "K": np.asarray(view.K, np.float64),
        "T_world_camera": np.asarray(T_world_camera, np.float64),
    }
    with atomic_path(Path(out)) as tmp, open(tmp, "wb") as f:
        np.savez(f, header=np.array(json.dumps(header)), **arrays)
    return Path(out)
