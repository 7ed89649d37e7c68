"""The masks stage's per-frame work at the size of a real Aria RGB view, before and after.

The stage propagates the annotated object's 3-D points into every other frame
(``pipeline.masks.propagate``): project them, keep the visible ones, close and fill the splat,
refine it with GrabCut. Here: a sphere 16 cm across, 0.5 m in front of a 1408 x 1408 pinhole
view (f = 610 px; about 200 px across), its 30 k front points, a textured image. The frame is
also read as the stage reads it (its depth PNG decoded, the mask PNG encoded). Three
configurations in the same process:

- **baseline** (``window=False``): the closing, hole filling and GrabCut's initial labels
  computed on the whole frame, one frame after the other, as the stage did before;
- **now**: the same steps in the window around the mask (the same result: ``test_masks.py``);
- **now, N threads**: the same, frames on as many threads as the machine has cores, as the stage
  runs them (``pipeline/threads.py``; its s/frame is the wall time over the frames).

    python packages/aria2mano/benchmarks/bench_masks_frame.py [--frames 10] [--out out/benchmarks]
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from types import SimpleNamespace

import cv2
import numpy as np
from before_after import seconds_per_frame, write_before_after

from aria2mano.pipeline.masks import MaskParams, propagate
from aria2mano.pipeline.views import PinholeView

SIZE, FOCAL = 1408, 610.0


def scene() -> tuple[PinholeView, np.ndarray, np.ndarray, bytes]:
    """The view, the sphere's front points (camera frame), the image and a depth PNG."""
    c = (SIZE - 1) / 2
    K = np.array([[FOCAL, 0, c], [0, FOCAL, c], [0, 0, 1.0]])
    view = PinholeView(SimpleNamespace(label="camera-rgb"), K, SIZE, SIZE, None)
    rng = np.random.default_rng(0)
    d = rng.normal(size=(60000, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    points = np.array([0.0, 0.0, 0.5]) + 0.08 * d[d[:, 2] < 0]
    image = cv2.GaussianBlur(rng.integers(0, 255, (SIZE, SIZE, 3), dtype=np.uint8), (0, 0), 2)
    yy, xx = np.mgrid[:SIZE, :SIZE]
    disc = np.hypot(yy - c, xx - c) < FOCAL * 0.08 / 0.5
    image[disc] = (40, 160, 220)
    depth = np.where(disc, 0.45, 1.2).astype(np.float32)
    png = cv2.imencode(".png", np.round(depth * 1000).astype(np.uint16))[1].tobytes()
    return view, points, image, png


def run(window: bool, frames: int, threads: int = 1) -> dict:
    view, points, image, png = scene()
    params = MaskParams()

    def frame(_: int) -> np.ndarray:
        raw = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_UNCHANGED)
        depth = raw.astype(np.float32) / 1000.0
        mask = propagate(points, view, np.eye(4), depth, image, params=params, window=window)
        cv2.imencode(".png", mask.astype(np.uint8) * 255)
        return mask

    s = seconds_per_frame(frame, frames, threads)
    mask = frame(0)
    config = "now" if window else "baseline"
    return {
        "config": config if threads == 1 else f"{config}, {threads} threads",
        "s_per_frame": round(s, 4),
        "frames_per_s": round(1 / s, 2),
        "mask_px": int(mask.sum()),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--out", type=Path, default=Path("out/benchmarks"))
    args = ap.parse_args()
    rows = [run(False, args.frames), run(True, args.frames)]
    if (os.cpu_count() or 1) > 1:
        rows.append(run(True, args.frames, os.cpu_count()))
    lines = ["| config | s/frame | frames/s | mask pixels |", "|---|---:|---:|---:|"]
    lines += [
        f"| {r['config']} | {r['s_per_frame']:.3f} | {r['frames_per_s']:.2f} | {r['mask_px']} |" for r in rows
    ]
    write_before_after(args.out, "masks_frame", lines, rows)


if __name__ == "__main__":
    main()
