"""Undistorted pinhole views of a recording's cameras, and moving depth between views.

Every stage works in pinhole views (docs/formats.md §5 ``pinhole_view``): the RGB camera and the
left front camera, each resampled from its raw calibration to a pinhole camera with the raw
focal length and image size, at the same pose. Frames of all cameras share timestamps here;
for each camera frame the device pose comes from the trajectory at that time.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import ArrayLike

from aria2mano.geometry.cameras import Camera, pinhole_maps
from aria2mano.io.recording import CameraStream

VIEW_LABELS = ("camera-rgb", "slam-front-left")  # views that become dataset entries


@dataclass(frozen=True)
class PinholeView:
    """A pinhole view of one camera stream: K (3x3), size, pose in the device frame, and the
    resampling maps from the raw frames."""

    stream: CameraStream
    K: np.ndarray
    width: int
    height: int
    maps: tuple[np.ndarray, np.ndarray, np.ndarray]

    @property
    def label(self) -> str:
        return self.stream.label

    @property
    def T_device_camera(self) -> np.ndarray:
        return self.stream.camera.T_device_camera

    def image(self, index: int) -> np.ndarray:
        return self.remap(self.stream.image(index))

    def remap(self, raw: np.ndarray, nearest: bool = False) -> np.ndarray:
        mx, my, valid = self.maps
        out = cv2.remap(
            raw, mx, my, cv2.INTER_NEAREST if nearest else cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT
        )
        out[~valid] = 0
        return out

    def from_raw(self, uv_raw: ArrayLike) -> np.ndarray:
        """Raw (distorted) image pixels (N, 2) -> this view's pixels, through the camera model."""
        uv_raw = np.asarray(uv_raw, np.float64).reshape(-1, 2)
        if not len(uv_raw):
            return np.zeros((0, 2))
        ray = self.stream.camera.unproject(uv_raw)
        return ray[:, :2] / ray[:, 2:] * np.diag(self.K)[:2] + self.K[:2, 2]

    def project(self, points_device: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Device-frame points (..., 3) -> pixels (..., 2) and camera-frame depth (...)."""
        T = self.T_device_camera
        p = (points_device - T[:3, 3]) @ T[:3, :3]
        z = p[..., 2]
        uv = p[..., :2] / np.where(np.abs(z) > 1e-9, z, 1e-9)[..., None] * np.diag(self.K)[:2] + self.K[:2, 2]
        return uv, z

    def project_world(self, T_world_camera: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World points (..., 3) -> pixels (..., 2) and whether each lands in front, in the image,
        for the camera at pose ``T_world_camera``."""
        T = np.linalg.inv(T_world_camera)
        p = points @ T[:3, :3].T + T[:3, 3]
        z = p[..., 2]
        uv = p[..., :2] / np.where(np.abs(z) > 1e-9, z, 1e-9)[..., None] * np.diag(self.K)[:2] + self.K[:2, 2]
        return uv, self.inside(uv, z)

    def inside(self, uv: np.ndarray, z: np.ndarray) -> np.ndarray:
        u, v = uv[..., 0], uv[..., 1]
        return (z > 1e-3) & (u >= 0) & (v >= 0) & (u <= self.width - 1) & (v <= self.height - 1)

    def to_json(self) -> dict:
        return {
            "format": "hug.stage_status",
            "version": 1,
            "part": "pinhole_view",
            "label": self.label,
            "K": self.K.tolist(),
            "width": self.width,
            "height": self.height,
            "T_device_camera": self.T_device_camera.tolist(),
        }


def pinhole_view(stream: CameraStream) -> PinholeView:
    cam: Camera = stream.camera
    f = cam.focal[0]
    K = np.array([[f, 0.0, (cam.width - 1) / 2], [0.0, f, (cam.height - 1) / 2], [0.0, 0.0, 1.0]])
    return PinholeView(stream, K, cam.width, cam.height, pinhole_maps(cam, K, cam.width, cam.height))


def pixel_rays(K: np.ndarray, width: int, height: int) -> np.ndarray:
    """(H, W, 3) rays with z = 1 through every pixel of a pinhole view."""
    u, v = np.meshgrid(np.arange(width, dtype=np.float64), np.arange(height, dtype=np.float64))
    return np.stack([u, v, np.ones_like(u)], -1) @ np.linalg.inv(K).T


def splat_depth(points_device: np.ndarray, view: PinholeView) -> np.ndarray:
    """Z-buffer device-frame points (P, 3) into a view: (H, W) float32 metres, 0 = empty."""
    uv, z = view.project(points_device)
    ok = view.inside(uv, z)
    ui = np.round(uv[ok, 0]).astype(np.int64)
    vi = np.round(uv[ok, 1]).astype(np.int64)
    flat = np.full(view.width * view.height, np.inf)
    np.minimum.at(flat, vi * view.width + ui, z[ok])
    flat[~np.isfinite(flat)] = 0.0
    return flat.reshape(view.height, view.width).astype(np.float32)


def fill_holes(depth: np.ndarray, max_px: float) -> np.ndarray:
    """Nearest-neighbour fill of empty pixels within ``max_px`` of a measured one, which closes
    the gaps left by splatting a coarser view into a finer one. OpenCV's distance transform with
    labels (5 x 5 mask: distances within 2 % of Euclidean, ties broken by scan order) gives each
    pixel its nearest measured one, about 7 times faster than an exact transform."""
    empty = depth <= 0
    if not empty.any() or empty.all():
        return depth
    dist, labels = cv2.distanceTransformWithLabels(
        empty.astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_5, labelType=cv2.DIST_LABEL_PIXEL
    )
    values = np.concatenate([[0.0], depth[~empty]]).astype(np.float32)  # label k: k-th measured pixel
    out = values[labels]  # pyright: ignore[reportCallIssue, reportArgumentType]  # int32 labels; the stub allows float
    out[dist > max_px] = 0.0
    return out
