"""The depth stage's per-frame work at the size of a real Aria recording, before and after.

A textured plane 1-2 m away, rendered at Aria's sizes: the front SLAM pair 640 x 480
(f = 240 px, 11 cm apart) and the RGB camera 1408 x 1408 (f = 610 px). Per frame, as the depth
stage does it (``pipeline.depth.DepthInViews``): rectify and match the pair, lift the
disparities to points, z-buffer them into the RGB and left views, fill the gaps, PNG-encode
depth and confidence. Three configurations run in the same process:

- **baseline**: the stage as it was: SGBM run twice (left, then the mirrored pair) for the
  left-right check, matching at full resolution, SciPy's exact distance transform for the fill,
  one frame after the other;
- **now**: the defaults: SGBM's own left-right check in one pass, views wider than
  ``max_match_width_px`` matched at half resolution, OpenCV's labelled distance transform;
- **now, N threads**: the same, frames on as many threads as the machine has cores, as the stage
  runs them (``pipeline/threads.py``; its s/frame is the wall time over the frames).

It reports seconds per frame, frames/s, the speed-ups, and the depth error against the plane's
true depth in both views (the precision the speed-up costs).

    python packages/aria2mano/benchmarks/bench_depth_frame.py [--frames 10] [--out out/benchmarks]
"""

from __future__ import annotations

import argparse
import os
from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np
from before_after import seconds_per_frame, write_before_after
from scipy import ndimage
from scipy.spatial.transform import Rotation

from aria2mano.depth.stereo import SGBMMatcher, rectify
from aria2mano.geometry.cameras import Camera
from aria2mano.pipeline.depth import DepthInViews, DepthParams
from aria2mano.pipeline.views import PinholeView, fill_holes

PLANE_NORMAL = np.array([0.45, 0.0, -1.0]) / np.linalg.norm([0.45, 0.0, -1.0])
PLANE_OFFSET = PLANE_NORMAL @ np.array([0.0, 0.0, 1.5])


def aria_cameras() -> tuple[Camera, Camera, Camera]:
    left = Camera("slam-front-left", "pinhole", np.array([240.0, 240.0, 319.5, 239.5]), 640, 480)
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler("y", 10.0, degrees=True).as_matrix()
    T[:3, 3] = [0.11, 0.005, -0.01]
    right = Camera("slam-front-right", "pinhole", np.array([240.0, 240.0, 319.5, 239.5]), 640, 480, T)
    T_rgb = np.eye(4)
    T_rgb[:3, 3] = [0.05, -0.01, 0.0]
    rgb = Camera("camera-rgb", "pinhole", np.array([610.0, 610.0, 703.5, 703.5]), 1408, 1408, T_rgb)
    return left, right, rgb


def plane_depth(cam: Camera) -> np.ndarray:
    """(H, W) depth along the camera's z axis of the plane, metres."""
    u, v = np.meshgrid(np.arange(cam.width), np.arange(cam.height))
    rays = cam.unproject(np.stack([u, v], -1).astype(float))
    rays = rays / rays[..., 2:]
    R, o = cam.T_device_camera[:3, :3], cam.T_device_camera[:3, 3]
    return (PLANE_OFFSET - PLANE_NORMAL @ o) / ((rays @ R.T) @ PLANE_NORMAL)


def render_plane(cam: Camera, texture: np.ndarray) -> np.ndarray:
    u, v = np.meshgrid(np.arange(cam.width), np.arange(cam.height))
    rays = cam.unproject(np.stack([u, v], -1).astype(float)) @ cam.T_device_camera[:3, :3].T
    origin = cam.T_device_camera[:3, 3]
    hit = origin + ((PLANE_OFFSET - PLANE_NORMAL @ origin) / (rays @ PLANE_NORMAL))[..., None] * rays
    side = np.cross(PLANE_NORMAL, [0.0, 1.0, 0.0])
    scale = texture.shape[0] / 4.0  # the texture spans 4 m
    s, t = (hit @ side + 2) * scale, (hit[..., 1] + 2) * scale
    return cv2.remap(texture, s.astype(np.float32), t.astype(np.float32), cv2.INTER_LINEAR)


def exact_fill(depth: np.ndarray, max_px: float) -> np.ndarray:
    """The fill the stage used before: SciPy's exact Euclidean distance transform."""
    empty = depth <= 0
    if not empty.any() or empty.all():
        return depth
    dist, (iy, ix) = ndimage.distance_transform_edt(empty, return_indices=True)
    out = depth[iy, ix]
    out[dist > max_px] = 0.0
    return out.astype(np.float32)


def view_of(cam: Camera) -> PinholeView:
    from types import SimpleNamespace

    from aria2mano.geometry.cameras import pinhole_maps

    f = cam.focal[0]
    K = np.array([[f, 0.0, (cam.width - 1) / 2], [0.0, f, (cam.height - 1) / 2], [0.0, 0.0, 1.0]])
    stream = SimpleNamespace(camera=cam, label=cam.label)
    return PinholeView(stream, K, cam.width, cam.height, pinhole_maps(cam, K, cam.width, cam.height))


def run(config: str, frames: int, threads: int = 1) -> dict:
    left, right, rgb = aria_cameras()
    rng = np.random.default_rng(1)
    texture = cv2.resize(
        rng.uniform(0, 255, (200, 200)).astype(np.float32), (1600, 1600), interpolation=cv2.INTER_CUBIC
    )
    texture = np.clip(texture, 0, 255).astype(np.uint8)
    images = render_plane(left, texture), render_plane(right, texture)
    views = [view_of(rgb), view_of(left)]
    truth = {v.label: plane_depth(v.stream.camera) for v in views}
    pair = rectify(left, right, min_depth_m=0.2)
    params = DepthParams()
    matcher, fill = None, fill_holes
    if config == "baseline":
        params = replace(params, max_match_width_px=10**6)
        matcher = SGBMMatcher(max_disparity=pair.max_disparity, checks_left_right=False)
        fill = exact_fill
    into_views = DepthInViews(pair, views, params, matcher, fill)

    def frame(_: int) -> dict:
        maps = into_views(*images)
        for filled, measured in maps.values():
            cv2.imencode(".png", np.clip(np.round(filled * 1000), 0, 65535).astype(np.uint16))
            cv2.imencode(".png", (measured > 0).astype(np.uint8) * 255)
        return maps

    s = seconds_per_frame(frame, frames, threads)
    maps = frame(0)
    errors = {}
    for label, (filled, _) in maps.items():
        ok = filled > 0
        errors[label] = {
            "coverage": round(float(ok.mean()), 3),
            "median_error_pct": round(
                float(100 * np.median(np.abs(filled[ok] - truth[label][ok]) / truth[label][ok])), 3
            ),
        }
    name = config if threads == 1 else f"{config}, {threads} threads"
    return {"config": name, "s_per_frame": round(s, 4), "frames_per_s": round(1 / s, 2), "views": errors}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--out", type=Path, default=Path("out/benchmarks"))
    args = ap.parse_args()
    rows = [run("baseline", args.frames), run("now", args.frames)]
    if (os.cpu_count() or 1) > 1:
        rows.append(run("now", args.frames, os.cpu_count()))
    lines = [
        "| config | s/frame | frames/s | RGB view: coverage, median depth error % | left view: the same |",
        "|---|---:|---:|---|---|",
    ]
    for r in rows:
        v = r["views"]
        rgb, lv = v["camera-rgb"], v["slam-front-left"]
        cells = [f"{x['coverage']:.2f}, {x['median_error_pct']:.2f}" for x in (rgb, lv)]
        lines.append(
            f"| {r['config']} | {r['s_per_frame']:.3f} | {r['frames_per_s']:.2f} | {cells[0]} | {cells[1]} |"
        )
    write_before_after(args.out, "depth_frame", lines, rows)


if __name__ == "__main__":
    main()
