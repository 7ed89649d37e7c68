"""Camera models: pinhole and Aria's Fisheye624 (FisheyeRadTanThinPrism).

Points are in the camera frame (OpenCV axes: x right, y down, z forward, metres); pixels are
(u, v) with (0, 0) the centre of the top-left pixel. Both models share one interface, so the
readers, undistortion and the synthetic world treat every camera alike.

Fisheye624 (15 parameters ``[f, cx, cy, k0..k5, p0, p1, s0..s3]``, one focal length):
  θ = atan2(|(x, y)|, z),  θ_d = θ (1 + k0 θ² + k1 θ⁴ + … + k5 θ¹²),  m = θ_d (x, y) / |(x, y)|,
  then tangential (p0, p1) and thin-prism (s0..s3) terms on m with r² = |m|², and u = f m + c.
Unprojection inverts the tangential/prism step by Newton's method on m and the radial
polynomial by Newton's method on θ.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from aria2mano.errors import InputError

MODELS = ("pinhole", "fisheye624")


@dataclass(frozen=True)
class Camera:
    """One calibrated camera: ``model`` and its ``params`` at ``width`` x ``height`` pixels.

    ``T_device_camera`` (4x4) maps camera points into the Aria device frame; ``valid_radius``
    (pixels around (cx, cy)) bounds the usable image circle of a fisheye, None for no bound."""

    label: str
    model: str
    params: np.ndarray
    width: int
    height: int
    T_device_camera: np.ndarray = field(default_factory=lambda: np.eye(4))
    valid_radius: float | None = None

    @property
    def focal(self) -> tuple[float, float]:
        p = self.params
        return (float(p[0]), float(p[1])) if self.model == "pinhole" else (float(p[0]), float(p[0]))

    @property
    def principal_point(self) -> tuple[float, float]:
        p = self.params
        return (float(p[2]), float(p[3])) if self.model == "pinhole" else (float(p[1]), float(p[2]))

    def project(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Camera-frame points (..., 3) -> pixels (..., 2) and a mask of points in front (z > 0)."""
        p = np.asarray(points, np.float64)
        front = p[..., 2] > 1e-9
        if self.model == "pinhole":
            z = np.where(front, p[..., 2], 1.0)
            m = p[..., :2] / z[..., None]
        else:
            m = _fisheye_distort(p, self.params)
        f, c = np.array(self.focal), np.array(self.principal_point)
        return m * f + c, front

    def unproject(self, uv: np.ndarray) -> np.ndarray:
        """Pixels (..., 2) -> unit rays (..., 3) in the camera frame."""
        uv = np.asarray(uv, np.float64)
        m = (uv - np.array(self.principal_point)) / np.array(self.focal)
        if self.model == "pinhole":
            ray = np.concatenate([m, np.ones_like(m[..., :1])], axis=-1)
        else:
            ray = _fisheye_undistort(m, self.params)
        return ray / np.linalg.norm(ray, axis=-1, keepdims=True)

    def in_image(self, uv: np.ndarray) -> np.ndarray:
        """Pixels inside the image (and inside the valid circle when there is one)."""
        u, v = uv[..., 0], uv[..., 1]
        ok = (u >= -0.5) & (v >= -0.5) & (u <= self.width - 0.5) & (v <= self.height - 0.5)
        if self.valid_radius is not None:
            c = np.array(self.principal_point)
            ok &= np.linalg.norm(uv - c, axis=-1) <= self.valid_radius
        return ok

    def to_json(self) -> dict:
        return {
            "format": "hug.recording",
            "version": 1,
            "part": "camera_calibration",
            "label": self.label,
            "model": self.model,
            "params": [float(x) for x in self.params],
            "width": int(self.width),
            "height": int(self.height),
            "T_device_camera": np.asarray(self.T_device_camera, float).tolist(),
            "valid_radius": None if self.valid_radius is None else float(self.valid_radius),
        }


def camera_from_json(doc: dict, where: str) -> Camera:
    """A Camera from a ``calibration/<label>.json`` document; InputError names ``where``."""
    model = doc.get("model")
    if model not in MODELS:
        raise InputError(f"{where}: model: expected one of {', '.join(MODELS)}, got {model!r}")
    params = np.asarray(doc.get("params", []), dtype=np.float64)
    n = 4 if model == "pinhole" else 15
    if params.shape != (n,) or not np.isfinite(params).all():
        raise InputError(f"{where}: params: expected {n} finite numbers for {model}")
    try:
        width, height = int(doc["width"]), int(doc["height"])
        T = np.asarray(doc["T_device_camera"], dtype=np.float64)
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"{where}: expected width, height and T_device_camera ({exc})") from None
    if width <= 0 or height <= 0:
        raise InputError(f"{where}: width/height: expected positive sizes")
    if T.shape != (4, 4) or not np.allclose(T[3], [0, 0, 0, 1]):
        raise InputError(f"{where}: T_device_camera: expected a 4x4 rigid transform")
    if not np.allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-5):
        raise InputError(f"{where}: T_device_camera: rotation is not orthonormal")
    radius = doc.get("valid_radius")
    return Camera(
        str(doc.get("label", "")), model, params, width, height, T, None if radius is None else float(radius)
    )


def read_camera(path: Path) -> Camera:
    try:
        doc = json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise InputError(f"{path}: expected a camera calibration JSON ({exc})") from None
    return camera_from_json(doc, str(path))


def pinhole(label: str, K: np.ndarray, width: int, height: int, T_device_camera: np.ndarray) -> Camera:
    """A pinhole Camera from a 3x3 intrinsics matrix."""
    params = np.array([K[0, 0], K[1, 1], K[0, 2], K[1, 2]], dtype=np.float64)
    return Camera(label, "pinhole", params, width, height, np.asarray(T_device_camera, float))


def intrinsics(camera: Camera) -> np.ndarray:
    """K (3x3) of a pinhole camera."""
    (fx, fy), (cx, cy) = camera.focal, camera.principal_point
    return np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])


# --- Fisheye624 --------------------------------------------------------------------------------


def _tangential_prism(m: np.ndarray, p: np.ndarray) -> np.ndarray:
    x, y = m[..., 0], m[..., 1]
    r2 = x * x + y * y
    p0, p1, s0, s1, s2, s3 = p[9:15]
    dx = p0 * (2 * x * x + r2) + 2 * p1 * x * y + s0 * r2 + s1 * r2 * r2
    dy = p1 * (2 * y * y + r2) + 2 * p0 * x * y + s2 * r2 + s3 * r2 * r2
    return m + np.stack([dx, dy], axis=-1)


def _radial(theta: np.ndarray, k: np.ndarray) -> np.ndarray:
    t2 = theta * theta
    poly = np.zeros_like(theta)
    for coef in k[::-1]:
        poly = (poly + coef) * t2
    return theta * (1.0 + poly)


def _fisheye_distort(points: np.ndarray, p: np.ndarray) -> np.ndarray:
    xy = points[..., :2]
    r = np.linalg.norm(xy, axis=-1)
    theta = np.arctan2(r, points[..., 2])
    theta_d = _radial(theta, p[3:9])
    scale = np.where(r > 1e-12, theta_d / np.maximum(r, 1e-12), 1.0 / np.maximum(points[..., 2], 1e-12))
    return _tangential_prism(xy * scale[..., None], p)


def _fisheye_undistort(target: np.ndarray, p: np.ndarray, iterations: int = 20) -> np.ndarray:
    # Tangential + thin prism: Newton on m with a numerical 2x2 Jacobian (the terms are small).
    m = target.copy()
    ex, ey = np.array([1e-7, 0.0]), np.array([0.0, 1e-7])
    for _ in range(iterations):
        f0 = _tangential_prism(m, p) - target
        jx = (_tangential_prism(m + ex, p) - target - f0) / 1e-7
        jy = (_tangential_prism(m + ey, p) - target - f0) / 1e-7
        det = jx[..., 0] * jy[..., 1] - jy[..., 0] * jx[..., 1]
        step_x = (jy[..., 1] * f0[..., 0] - jy[..., 0] * f0[..., 1]) / det
        step_y = (-jx[..., 1] * f0[..., 0] + jx[..., 0] * f0[..., 1]) / det
        m = m - np.stack([step_x, step_y], axis=-1)
    # Radial: solve θ_d(θ) = |m| by Newton from θ = |m|.
    theta_d = np.linalg.norm(m, axis=-1)
    theta = theta_d.copy()
    k = p[3:9]
    for _ in range(iterations):
        t2 = theta * theta
        deriv = 1.0 + sum((2 * i + 3) * k[i] * t2 ** (i + 1) for i in range(6))
        theta = theta - (_radial(theta, k) - theta_d) / deriv
    direction = np.where(theta_d[..., None] > 1e-12, m / np.maximum(theta_d, 1e-12)[..., None], 0.0)
    return np.concatenate([np.sin(theta)[..., None] * direction, np.cos(theta)[..., None]], axis=-1)


def pinhole_maps(
    src: Camera, K: np.ndarray, width: int, height: int, R_src_dst: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """cv2.remap maps that resample an image of ``src`` into a pinhole view ``K`` (width x height)
    at the same centre, turned by ``R_src_dst`` (destination axes in the source camera frame).

    Returns (map_x, map_y, valid): float32 source pixels per destination pixel, and where the
    destination ray lands inside the source image (and its valid circle)."""
    u, v = np.meshgrid(np.arange(width, dtype=np.float64), np.arange(height, dtype=np.float64))
    rays = np.stack([u, v, np.ones_like(u)], -1) @ np.linalg.inv(K).T
    if R_src_dst is not None:
        rays = rays @ np.asarray(R_src_dst).T
    uv, front = src.project(rays)
    valid = front & src.in_image(uv)
    return uv[..., 0].astype(np.float32), uv[..., 1].astype(np.float32), valid
