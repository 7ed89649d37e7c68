"""RGB-D frames for prediction (``hug.rgbd_frame`` v1, docs/formats.md §9a) and their model view.

A frame is any npz with ``rgb`` (H, W, 3) uint8, ``depth`` (H, W) float metres along the camera
z axis (0 = no surface) and pinhole ``K``; ``T_world_camera``, ``labels`` and a header with
per-object ``clicks`` are optional. ``model_view`` cuts the square window around the click that
the model sees and resizes it to 224 x 224, scaling K with it (the dataset's images are such
224 x 224 resamplings of undistorted views, docs/formats.md §6).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from hug_grasp.errors import InputError
from hug_grasp.io.headers import read_npz_arrays

SIZE = 224
MAX_PLAUSIBLE_DEPTH_M = 20.0  # a median beyond this is millimetres (or garbage), not metres


@dataclass(frozen=True)
class RgbdFrame:
    path: Path
    rgb: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray  # (H, W) float32 metres, 0 = invalid
    K: np.ndarray  # (3, 3) float64 pinhole intrinsics
    T_world_camera: np.ndarray | None = None  # (4, 4), OpenCV camera axes
    labels: np.ndarray | None = None  # (H, W) int, 0 = background
    clicks: dict[str, tuple[int, int]] = field(default_factory=dict)  # object name -> (u, v)

    @property
    def size(self) -> tuple[int, int]:
        return self.rgb.shape[1], self.rgb.shape[0]

    def object_at(self, u: int, v: int) -> str | None:
        """The named object under pixel (u, v): the header click at that pixel, or the one on
        the same label."""
        for name, click in self.clicks.items():
            if click == (u, v):
                return name
        if self.labels is None or self.labels[v, u] == 0:
            return None
        for name, (cu, cv) in self.clicks.items():
            if self.labels[cv, cu] == self.labels[v, u]:
                return name
        return None


def read_rgbd_frame(path: str | os.PathLike[str]) -> RgbdFrame:
    """Load and check a frame; each failed check is one ``InputError`` naming file and field."""
    path = Path(path)
    header, data = read_npz_arrays(path, "npz RGB-D frame with rgb, depth and K")
    header = header or {}  # plain npz files (no header) are frames too
    version = header.get("version", 1)
    if header.get("format", "hug.rgbd_frame") != "hug.rgbd_frame" or not (
        isinstance(version, int) and not isinstance(version, bool) and version == 1
    ):
        raise InputError(
            f"{path}: expected hug.rgbd_frame version 1, got {header.get('format')!r} "
            f"version {header.get('version')!r}"
        )
    for name in ("rgb", "depth", "K"):
        if name not in data:
            raise InputError(f"{path}: missing array {name!r} (expected rgb, depth and K)")
    clicks = {str(k): (int(c[0]), int(c[1])) for k, c in header.get("clicks", {}).items()}
    return rgbd_frame(
        data["rgb"],
        data["depth"],
        data["K"],
        data.get("T_world_camera"),
        labels=data.get("labels"),
        clicks=clicks,
        path=path,
    )


def rgbd_frame(
    rgb: np.ndarray,
    depth: np.ndarray,
    K: np.ndarray,
    T_world_camera: np.ndarray | None = None,
    *,
    labels: np.ndarray | None = None,
    clicks: dict[str, tuple[int, int]] | None = None,
    path: str | os.PathLike[str] = "frame",
) -> RgbdFrame:
    """A frame from arrays, checked as a file is: rgb (H, W, 3) uint8, depth (H, W) float metres
    (0, NaN or inf = invalid; a median over 20 m is taken for millimetres and refused), K (3, 3)
    pinhole intrinsics with the principal point in the middle 60 % of the image (K of another
    image size is refused), T_world_camera (4, 4) rigid or None, labels (H, W) or None. ``path`` names the
    frame in errors and outputs (its stem is the grasps' ``view_id``)."""
    path = Path(path)
    rgb, depth = np.asarray(rgb), np.asarray(depth)
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise InputError(f"{path}: rgb: expected (H, W, 3) uint8, got {rgb.shape} {rgb.dtype}")
    if depth.shape != rgb.shape[:2]:
        raise InputError(f"{path}: depth: expected shape {rgb.shape[:2]} (as rgb), got {depth.shape}")
    if not np.issubdtype(depth.dtype, np.floating):
        raise InputError(
            f"{path}: depth: expected float metres, got {depth.dtype} (integer millimetres? divide by 1000)"
        )
    depth = np.where(np.isfinite(depth) & (depth > 0), depth, 0).astype(np.float32)
    valid = depth[depth > 0]
    if not len(valid):
        raise InputError(f"{path}: depth: no valid pixel")
    if np.median(valid) > MAX_PLAUSIBLE_DEPTH_M:
        raise InputError(
            f"{path}: depth: median {np.median(valid):.0f}, expected metres "
            "(this looks like millimetres: divide by 1000)"
        )
    K = np.asarray(K, np.float64)
    if (
        K.shape != (3, 3)
        or not np.isfinite(K).all()
        or K[0, 0] <= 0
        or K[1, 1] <= 0
        or not np.allclose(K[2], [0, 0, 1])
    ):
        raise InputError(f"{path}: K: expected 3x3 pinhole intrinsics [[fx,0,cx],[0,fy,cy],[0,0,1]]")
    h, w = depth.shape
    cx, cy = K[0, 2], K[1, 2]
    if not (0.2 * w <= cx <= 0.8 * w and 0.2 * h <= cy <= 0.8 * h):
        raise InputError(
            f"{path}: K: principal point ({cx:.1f}, {cy:.1f}) is not near the middle of the {w}x{h} "
            "image (intrinsics of another image size? scale K with the image)"
        )
    T = T_world_camera
    if T is not None:
        T = np.asarray(T, np.float64)
        R = T[:3, :3] if T.shape == (4, 4) else None
        if (
            R is None
            or not np.isfinite(T).all()
            or not np.allclose(T[3], [0, 0, 0, 1])
            or np.abs(R @ R.T - np.eye(3)).max() > 1e-4
            or abs(np.linalg.det(R) - 1) > 1e-4
        ):
            raise InputError(
                f"{path}: T_world_camera: expected a 4x4 rigid transform (finite, rotation orthonormal "
                "with det +1, metres; not scaled or mirrored)"
            )
    if labels is not None and labels.shape != depth.shape:
        raise InputError(f"{path}: labels: expected shape {depth.shape}, got {labels.shape}")
    return RgbdFrame(path, rgb, depth, K, T, labels, dict(clicks or {}))


def check_click(frame: RgbdFrame, click: tuple[int, int]) -> None:
    u, v = click
    w, h = frame.size
    if not (0 <= u < w and 0 <= v < h):
        raise InputError(f"click {u},{v}: outside the {w}x{h} image of {frame.path}", param="click")
    if frame.depth[v, u] <= 0:
        raise InputError(
            f"click {u},{v}: no valid depth at that pixel of {frame.path} (click on the object)",
            param="click",
        )


@dataclass(frozen=True)
class ModelView:
    """The 224 x 224 window the model sees; ``K`` and ``click`` are in its pixels."""

    image: np.ndarray  # (224, 224, 3) uint8
    depth: np.ndarray  # (224, 224) float32 metres
    K: np.ndarray
    click: tuple[int, int]
    window: tuple[int, int, int]  # x0, y0, side in source pixels


def model_view(frame: RgbdFrame, click: tuple[int, int]) -> ModelView:
    """The largest square window centred on the click (shifted to stay inside the image),
    resized to 224 x 224: RGB by area averaging, depth by nearest neighbour (no mixed depths)."""
    check_click(frame, click)
    w, h = frame.size
    side = min(w, h)
    x0 = int(np.clip(click[0] - side // 2, 0, w - side))
    y0 = int(np.clip(click[1] - side // 2, 0, h - side))
    s = SIZE / side
    image = cv2.resize(frame.rgb[y0 : y0 + side, x0 : x0 + side], (SIZE, SIZE), interpolation=cv2.INTER_AREA)
    depth = cv2.resize(
        frame.depth[y0 : y0 + side, x0 : x0 + side], (SIZE, SIZE), interpolation=cv2.INTER_NEAREST
    )
    # Pixel centres map as (x + 0.5) * s - 0.5 under resizing.
    K = frame.K.copy()
    K[0, 0] *= s
    K[1, 1] *= s
    K[0, 2] = (K[0, 2] - x0 + 0.5) * s - 0.5
    K[1, 2] = (K[1, 2] - y0 + 0.5) * s - 0.5
    u = int(np.clip(round((click[0] - x0 + 0.5) * s - 0.5), 0, SIZE - 1))
    v = int(np.clip(round((click[1] - y0 + 0.5) * s - 0.5), 0, SIZE - 1))
    if depth[v, u] <= 0:  # resampling lost the clicked pixel: its nearest valid neighbour
        valid = np.argwhere(depth > 0)
        v, u = (int(x) for x in valid[np.argmin(((valid - [v, u]) ** 2).sum(1))])
    return ModelView(image, depth, K, (u, v), (x0, y0, side))
