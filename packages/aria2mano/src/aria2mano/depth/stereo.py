"""Stereo depth: rectify the front camera pair, match, check left against right, triangulate.

Rectification here is computed from the calibrations directly (no OpenCV stereoRectify, which
wants pinhole + OpenCV distortion): both rectified views share the orientation whose x axis is
the baseline and whose z axis is the mean optical axis, and one pinhole K. A point at depth Z
(along the rectified z axis) then has disparity d = u_left − u_right = f·B / Z.

The matcher is pluggable: anything with ``__call__(left, right) -> disparity`` (float32 pixels,
NaN where there is no match) on rectified 8-bit images works, e.g. a learned stereo network
loaded from a local checkpoint; its disparities are checked left against right by matching the
mirrored pair too. A matcher whose ``checks_left_right`` is true does that check itself (the
default, OpenCV's semi-global matching, from the same cost volume in one pass: a third of the
time of two passes, the same depths).

Large views can be matched at a reduced ``scale`` (an integer factor: the rectified images are
area-averaged, the disparities found there); a depth at Z then has disparity f·B / (s·Z) pixels
of the reduced view, which costs precision (at 0.5 m on Aria's front pair, 21 px instead of 42)
and saves about s³ of the matching time.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import cv2
import numpy as np

from aria2mano.geometry.cameras import Camera, pinhole_maps


class Matcher(Protocol):
    def __call__(self, left: np.ndarray, right: np.ndarray) -> np.ndarray: ...


@dataclass(frozen=True)
class SGBMMatcher:
    """OpenCV semi-global block matching (3-way), sub-pixel disparities."""

    max_disparity: int = 128  # pixels, rounded up to a multiple of 16
    block_size: int = 5
    uniqueness: int = 10
    checks_left_right: bool = True  # OpenCV's disp12MaxDiff = 1 px: the left-right check inside

    def __call__(self, left: np.ndarray, right: np.ndarray) -> np.ndarray:
        n = int(np.ceil(self.max_disparity / 16) * 16)
        b = self.block_size
        sgbm = cv2.StereoSGBM.create(
            minDisparity=0,
            numDisparities=n,
            blockSize=b,
            P1=8 * b * b,
            P2=32 * b * b,
            disp12MaxDiff=1 if self.checks_left_right else -1,
            uniquenessRatio=self.uniqueness,
            speckleWindowSize=100,
            speckleRange=2,
            mode=cv2.STEREO_SGBM_MODE_SGBM_3WAY,
        )
        disp = sgbm.compute(left, right).astype(np.float32) / 16.0  # OpenCV's fixed point
        disp[disp <= 0] = np.nan
        return disp


@dataclass(frozen=True)
class RectifiedPair:
    """Two rectified pinhole views sharing ``K`` and orientation; the right one sits
    ``baseline_m`` along +x. ``R_left``/``R_right`` map rectified axes into each camera's frame."""

    K: np.ndarray
    width: int
    height: int
    baseline_m: float
    R_left: np.ndarray
    R_right: np.ndarray
    T_device_rect: np.ndarray  # pose of the rectified left view in the device frame
    max_disparity: int  # pixels of padding on the left: the disparity range to search
    maps_left: tuple[np.ndarray, np.ndarray, np.ndarray]
    maps_right: tuple[np.ndarray, np.ndarray, np.ndarray]

    def remap(self, image: np.ndarray, side: str, nearest: bool = False) -> np.ndarray:
        mx, my, valid = self.maps_left if side == "left" else self.maps_right
        out = cv2.remap(
            image, mx, my, cv2.INTER_NEAREST if nearest else cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT
        )
        out[~valid] = 0
        return out


def rectify(
    left: Camera, right: Camera, min_depth_m: float | None = None, fov_scale: float = 1.25
) -> RectifiedPair:
    """Rectify two calibrated cameras (any model).

    The views are ``fov_scale`` times the left image in each direction at 1/``fov_scale`` of its
    focal length (a fisheye sees more than a pinhole of its own size), and ``max_disparity``
    pixels wider on the left, where ``max_disparity`` = f·B / ``min_depth_m`` rounded up to 16 (none
    without ``min_depth_m``): a matcher cannot match the first ``max_disparity`` columns of the
    left view (their partners would lie left of the right view), so the padding puts those
    columns outside the left camera's field of view instead of over it."""
    f = left.focal[0] / fov_scale
    T_left_right = np.linalg.inv(left.T_device_camera) @ right.T_device_camera
    b = T_left_right[:3, 3]
    max_disparity = 0 if min_depth_m is None else int(np.ceil(f * np.linalg.norm(b) / min_depth_m / 16) * 16)
    width = round(left.width * fov_scale + max_disparity)
    height = round(left.height * fov_scale)
    x = b / np.linalg.norm(b)
    z = np.array([0.0, 0.0, 1.0]) + T_left_right[:3, 2]
    z = z - x * (z @ x)
    z /= np.linalg.norm(z)
    R_left = np.stack([x, np.cross(z, x), z], axis=1)  # rectified axes, as columns in the left frame
    R_right = T_left_right[:3, :3].T @ R_left
    cx = (left.width * fov_scale - 1) / 2 + max_disparity
    K = np.array([[f, 0.0, cx], [0.0, f, (height - 1) / 2], [0.0, 0.0, 1.0]])
    T = np.eye(4)
    T[:3, :3] = R_left
    T_device_rect = left.T_device_camera @ T
    return RectifiedPair(
        K,
        width,
        height,
        float(np.linalg.norm(b)),
        R_left,
        R_right,
        T_device_rect,
        max_disparity,
        pinhole_maps(left, K, width, height, R_left),
        pinhole_maps(right, K, width, height, R_right),
    )


def left_right_check(disp_left: np.ndarray, disp_right: np.ndarray, tolerance_px: float = 1.0) -> np.ndarray:
    """Pixels of the left disparity map whose match in the right map points back to them."""
    h, w = disp_left.shape
    u = np.arange(w)[None, :].repeat(h, 0)
    target = np.round(u - np.nan_to_num(disp_left, nan=-1e6)).astype(np.int64)
    inside = (target >= 0) & (target < w) & np.isfinite(disp_left)
    back = np.full_like(disp_left, np.nan)
    rows = np.arange(h)[:, None].repeat(w, 1)
    back[inside] = disp_right[rows[inside], target[inside]]
    return inside & (np.abs(back - disp_left) <= tolerance_px)


def scaled_K(K: np.ndarray, scale: int) -> np.ndarray:
    """The intrinsics of a view area-averaged by the integer ``scale``: pixel i of the reduced
    view covers pixels s·i … s·i + s − 1 of the full one."""
    Ks = K.copy()
    Ks[:2, :2] /= scale
    Ks[:2, 2] = (K[:2, 2] - (scale - 1) / 2) / scale
    return Ks


def stereo_depth(
    pair: RectifiedPair,
    left: np.ndarray,
    right: np.ndarray,
    matcher: Matcher | None = None,
    scale: int = 1,
) -> tuple[np.ndarray, np.ndarray]:
    """Depth (metres along the rectified z axis, 0 = invalid) and confidence (True where the
    left–right check passed) in the rectified left view, reduced by ``scale`` (intrinsics
    :func:`scaled_K`), from raw 8-bit gray images."""
    if matcher is None:  # the pair's disparity range when it has one, else SGBM's default
        matcher = SGBMMatcher(max(16, pair.max_disparity // scale)) if pair.max_disparity else SGBMMatcher()
    l_rect, r_rect = pair.remap(left, "left"), pair.remap(right, "right")
    valid = pair.maps_left[2]
    if scale > 1:
        size = (pair.width // scale, pair.height // scale)
        l_rect, r_rect = (cv2.resize(im, size, interpolation=cv2.INTER_AREA) for im in (l_rect, r_rect))
        valid = cv2.resize(valid.astype(np.uint8), size, interpolation=cv2.INTER_AREA) == 1
    disp = matcher(l_rect, r_rect)
    ok = np.isfinite(disp) & valid
    if not getattr(matcher, "checks_left_right", False):
        # The right view's disparities: match the mirrored pair, then mirror back.
        disp_r = matcher(r_rect[:, ::-1].copy(), l_rect[:, ::-1].copy())[:, ::-1]
        ok &= left_right_check(disp, disp_r)
    depth = np.zeros(disp.shape, np.float32)
    depth[ok] = pair.K[0, 0] / scale * pair.baseline_m / disp[ok]
    return depth, ok
