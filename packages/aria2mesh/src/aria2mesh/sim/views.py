"""Camera rigs and rendered view sets on disk (RGB JPEG/PNG, depth PNG in mm, label PNG)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike
from PIL import Image

from aria2mesh import __version__
from aria2mesh.io.atomic import atomic_path, write_json
from aria2mesh.sim.render import SceneRenderer, intrinsics, look_at

VIEWS_FORMAT, VERSION = "hug.views", 1


def ring_cameras(
    count: int,
    width: int,
    height: int,
    *,
    distance: float = 0.7,
    elevation_deg: float = 40.0,
    target: ArrayLike = (0.0, 0.0, 0.05),
    fovy_deg: float = 55.0,
    start_deg: float = -90.0,
) -> list[tuple[np.ndarray, np.ndarray]]:
    """(K, T_world_camera) for ``count`` cameras on a ring around ``target``, looking at it."""
    K = intrinsics(width, height, fovy_deg)
    target = np.asarray(target, dtype=float)
    el = np.deg2rad(elevation_deg)
    cams = []
    for k in range(count):
        az = np.deg2rad(start_deg + 360.0 * k / count)
        eye = target + distance * np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        cams.append((K, look_at(eye, target)))
    return cams


def _save_png(path: Path, array: np.ndarray) -> None:
    with atomic_path(path) as tmp:
        Image.fromarray(array).save(tmp, format="PNG")


def render_views(
    scene_xml: Path, cameras: list[tuple[np.ndarray, np.ndarray]], out: Path, width: int, height: int
) -> dict:
    """Render every camera; write ``out/view_XXX.{rgb,depth,mask}.png`` and ``out/views.json``.

    Depth is uint16 millimetres (0 = invalid); mask holds the object label (1 = first object).
    """
    renderer = SceneRenderer(scene_xml, width, height)
    out.mkdir(parents=True, exist_ok=True)
    views = []
    try:
        for k, (K, T) in enumerate(cameras):
            frame = renderer.render(K, T)
            stem = f"view_{k:03d}"
            _save_png(out / f"{stem}.rgb.png", frame.rgb)
            _save_png(
                out / f"{stem}.depth.png", np.round(frame.depth * 1000.0).clip(0, 65535).astype(np.uint16)
            )
            _save_png(out / f"{stem}.mask.png", frame.labels.astype(np.uint8))
            views.append(
                {
                    "rgb": f"{stem}.rgb.png",
                    "depth": f"{stem}.depth.png",
                    "mask": f"{stem}.mask.png",
                    "depth_scale": 0.001,
                    "K": K.tolist(),
                    "T_world_camera": T.tolist(),
                }
            )
    finally:
        renderer.close()
    doc = {
        "format": VIEWS_FORMAT,
        "version": VERSION,
        "width": width,
        "height": height,
        "objects": renderer.object_names,
        "views": views,
        "created_by": f"aria2mesh {__version__}",
    }
    write_json(out / "views.json", doc)
    return doc
