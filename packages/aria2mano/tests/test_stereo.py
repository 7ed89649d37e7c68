"""Stereo depth: rectification geometry, the left-right check, and depth of a textured plane."""

from __future__ import annotations

from dataclasses import replace

import cv2
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from aria2mano.depth.selfcheck import self_check
from aria2mano.depth.stereo import SGBMMatcher, left_right_check, rectify, scaled_K, stereo_depth
from aria2mano.geometry.cameras import Camera


def _pair(cant_deg: float = 10.0, baseline: float = 0.12) -> tuple[Camera, Camera]:
    params = np.array([200.0, 159.5, 119.5])
    left = Camera("slam-front-left", "pinhole", np.array([200.0, 200.0, 159.5, 119.5]), 320, 240)
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler("y", cant_deg, degrees=True).as_matrix()
    T[:3, 3] = [baseline, 0.01, -0.01]
    right = Camera("slam-front-right", "pinhole", np.r_[params[0], params], 320, 240, T)
    return left, right


def _front_pair() -> tuple[Camera, Camera]:
    """A pair the size of Aria's front SLAM cameras (640 x 480, f = 240 px, 11 cm apart)."""
    left = Camera("slam-front-left", "pinhole", np.array([240.0, 240.0, 319.5, 239.5]), 640, 480)
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler("y", 10.0, degrees=True).as_matrix()
    T[:3, 3] = [0.11, 0.005, -0.01]
    right = Camera("slam-front-right", "pinhole", np.array([240.0, 240.0, 319.5, 239.5]), 640, 480, T)
    return left, right


def test_rectified_rows_align_and_disparity_is_fb_over_z() -> None:
    left, right = _pair()
    pair = rectify(left, right)
    rng = np.random.default_rng(0)
    p_rect = np.c_[rng.uniform(-0.2, 0.2, (50, 2)), rng.uniform(0.4, 1.0, 50)]
    # Rectified left point -> each camera -> pixels -> back into the rectified views.
    p_left = p_rect @ pair.R_left.T
    T_left_right = np.linalg.inv(left.T_device_camera) @ right.T_device_camera
    p_right = (p_left - T_left_right[:3, 3]) @ T_left_right[:3, :3]
    uv = []
    for p, R in ((p_left, pair.R_left), (p_right, pair.R_right)):
        q = p @ R  # into rectified axes
        uv.append(q[:, :2] / q[:, 2:] * pair.K[0, 0] + pair.K[:2, 2])
    assert np.abs(uv[0][:, 1] - uv[1][:, 1]).max() < 1e-9
    disparity = uv[0][:, 0] - uv[1][:, 0]
    assert np.allclose(disparity, pair.K[0, 0] * pair.baseline_m / p_rect[:, 2])
    assert np.isclose(pair.baseline_m, np.linalg.norm([0.12, 0.01, -0.01]))


def test_left_right_check() -> None:
    d_left = np.array([[2.0, 2.0, np.nan, 1.0]])
    d_right = np.array([[2.0, 5.0, 1.0, 1.0]])
    # pixel 0: target -2 outside; 1: target -1 outside; 2: no match; 3: target 2 -> d_right 1.0 ok
    assert left_right_check(d_left, d_right).tolist() == [[False, False, False, True]]


@pytest.mark.parametrize("matcher", ["one pass", "two passes"])
@pytest.mark.parametrize("scale", [1, 2])
def test_depth_of_a_textured_plane(scale: int, matcher: str) -> None:
    """Render a random-dot plane at 0.6 m into both cameras; SGBM recovers its depth, with its
    own left-right check or ours (matching the mirrored pair), at full resolution or half
    (the intrinsics of the reduced view from scaled_K)."""
    left, right = _pair()
    pair = rectify(left, right)
    rng = np.random.default_rng(0)
    texture = rng.integers(0, 255, (600, 600)).astype(np.float32)
    texture = np.kron(texture, np.ones((2, 2)))  # 2 mm dots on a 2.4 m square

    def render(cam: Camera) -> np.ndarray:
        u, v = np.meshgrid(np.arange(cam.width), np.arange(cam.height))
        rays = cam.unproject(np.stack([u, v], -1).astype(float)) @ cam.T_device_camera[:3, :3].T
        origin = cam.T_device_camera[:3, 3]
        t = (0.6 - origin[2]) / rays[..., 2]
        hit = origin + t[..., None] * rays
        iu = np.clip(((hit[..., 0] + 1.2) / 0.002).astype(int), 0, 1199)
        iv = np.clip(((hit[..., 1] + 1.2) / 0.002).astype(int), 0, 1199)
        return texture[iv, iu].astype(np.uint8)

    sgbm = SGBMMatcher(max_disparity=128 // scale, checks_left_right=matcher == "one pass")
    depth, ok = stereo_depth(pair, render(left), render(right), sgbm, scale)
    assert depth.shape == (pair.height // scale, pair.width // scale)
    u, v = np.meshgrid(np.arange(pair.width // scale), np.arange(pair.height // scale))
    rays = np.stack([u, v, np.ones_like(u)], -1) @ np.linalg.inv(scaled_K(pair.K, scale)).T
    z_left = rays @ pair.R_left.T
    truth = 0.6 / z_left[..., 2] * rays[..., 2]  # depth along the rectified axis
    assert ok.mean() > 0.25  # SGBM leaves the leftmost max_disparity columns empty
    assert np.median(np.abs(depth[ok] - truth[ok])) < 0.005 * scale


def test_the_fill_is_scipys_exact_nearest_fill() -> None:
    """fill_holes (OpenCV's labelled distance transform) against SciPy's exact one, on a slanted
    depth splatted every 3.2 px as a coarse view into a fine one: the same pixels filled, nearly
    all with the same value, the rest (ties and near-ties of the approximate distance) with that
    of a neighbour of the nearest measured pixel, one grid step (≤ 4 px of slope) away."""
    from scipy import ndimage

    from aria2mano.pipeline.views import fill_holes

    h, w = 400, 500
    slope = 0.001  # metres per pixel
    xx = np.broadcast_to(np.arange(w), (h, w))
    plane = (0.5 + slope * xx).astype(np.float32)
    sparse = np.zeros((h, w), np.float32)
    rows, cols = (np.arange(20, n - 20, 3.2).astype(int) for n in (h, w))
    sparse[np.ix_(rows, cols)] = plane[np.ix_(rows, cols)]
    dist, (iy, ix) = ndimage.distance_transform_edt(sparse <= 0, return_indices=True)
    exact = np.where(dist <= 4.0, sparse[iy, ix], 0.0)
    filled = fill_holes(sparse, 4.0)
    assert np.array_equal(filled > 0, exact > 0)
    assert (filled == exact).mean() > 0.95
    assert np.abs(filled - exact).max() <= 4 * slope + 1e-6


def _render_slanted_plane(
    cam: Camera, texture: np.ndarray, T_world_device: np.ndarray | None = None
) -> np.ndarray:
    """A textured plane whose depth runs from about 1 m to 2 m across the view (world frame; the
    device at ``T_world_device``, by default the world's origin)."""
    n = np.array([0.45, 0.0, -1.0]) / np.linalg.norm([0.45, 0.0, -1.0])
    d = n @ np.array([0.0, 0.0, 1.5])
    T = (np.eye(4) if T_world_device is None else T_world_device) @ cam.T_device_camera
    u, v = np.meshgrid(np.arange(cam.width), np.arange(cam.height))
    rays = cam.unproject(np.stack([u, v], -1).astype(float)) @ T[:3, :3].T
    origin = T[:3, 3]
    hit = origin + ((d - n @ origin) / (rays @ n))[..., None] * rays
    side = np.cross(n, [0.0, 1.0, 0.0])
    s, t = hit @ side, hit[..., 1]  # metres along the plane
    scale = texture.shape[0] / 4.0  # the texture spans 4 m
    return cv2.remap(
        texture, ((s + 2) * scale).astype(np.float32), ((t + 2) * scale).astype(np.float32), cv2.INTER_LINEAR
    )


@pytest.mark.parametrize("axis", ["x", "z"])
def test_a_turned_right_camera_is_found_and_fixed(axis: str) -> None:
    """The right camera really sits 0.7° turned about its own x (or z) axis from its calibration:
    the rows of the rectified pair are off by more than a pixel, the self-check brings them under
    0.3 px, and the depth in the 1-2 m band then matches the correctly calibrated run's."""
    left, right = _front_pair()
    rng = np.random.default_rng(1)
    texture = cv2.resize(
        rng.uniform(0, 255, (100, 100)).astype(np.float32), (800, 800), interpolation=cv2.INTER_CUBIC
    )
    texture = np.clip(texture, 0, 255).astype(np.uint8)
    turned = right.T_device_camera.copy()
    turned[:3, :3] = turned[:3, :3] @ Rotation.from_euler(axis, 0.7, degrees=True).as_matrix()
    true_right = replace(right, T_device_camera=turned)
    frames = [(_render_slanted_plane(left, texture), _render_slanted_plane(true_right, texture))]
    reference_pair = rectify(left, true_right, min_depth_m=0.5)  # what a right calibration gives
    reference, ok_ref = stereo_depth(reference_pair, *frames[0])
    pair, check = self_check(left, right, frames, min_depth_m=0.5)
    assert check.residual_before_px > 1.0, check
    assert check.residual_after_px < 0.3, check
    depth, ok = stereo_depth(pair, *frames[0])
    band = ok & ok_ref & (reference > 1.0) & (reference < 2.0)
    assert band.sum() > 1000
    assert np.median(np.abs(depth[band] - reference[band]) / reference[band]) < 0.03


def _turned_about_y() -> tuple[Camera, Camera, Camera, np.ndarray]:
    """The front pair whose right camera really sits 0.7° turned about its own y axis, and the
    texture of the plane they see."""
    left, right = _front_pair()
    rng = np.random.default_rng(1)
    texture = cv2.resize(
        rng.uniform(0, 255, (100, 100)).astype(np.float32), (800, 800), interpolation=cv2.INTER_CUBIC
    )
    texture = np.clip(texture, 0, 255).astype(np.uint8)
    turned = right.T_device_camera.copy()
    turned[:3, :3] = turned[:3, :3] @ Rotation.from_euler("y", 0.7, degrees=True).as_matrix()
    return left, right, replace(right, T_device_camera=turned), texture


def _seen_from(
    T_world_device: np.ndarray, left: Camera, right: Camera, texture: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    return _render_slanted_plane(left, texture, T_world_device), _render_slanted_plane(
        right, texture, T_world_device
    )


def test_a_turn_about_the_vertical_axis_is_not_seen_in_the_rows() -> None:
    """The limit of the row check: a turn about the camera's y axis shifts disparities, not rows.
    Without the device's poses (no metric cue) the rows stay within a pixel, nothing is refined
    and the depth stays wrong."""
    left, right, true_right, texture = _turned_about_y()
    frames = [(_render_slanted_plane(left, texture), _render_slanted_plane(true_right, texture))]
    reference, ok_ref = stereo_depth(rectify(left, true_right, min_depth_m=0.5), *frames[0])
    pair, check = self_check(left, right, frames, min_depth_m=0.5)
    assert check.residual_before_px < 1.0
    assert check.disparity_offset_before_px is None
    depth, ok = stereo_depth(pair, *frames[0])
    band = ok & ok_ref & (reference > 1.0) & (reference < 2.0)
    assert np.median(np.abs(depth[band] - reference[band]) / reference[band]) > 0.05


def test_the_head_motion_finds_and_fixes_a_turn_about_the_vertical_axis() -> None:
    """With the trajectory's poses of two frames 8 cm apart, the metric check triangulates the
    plane from the head's motion: the disparities are off by more than a pixel, refining the
    right camera's turn brings them under 0.3 px, and the depth in the 1-2 m band then matches
    the correctly calibrated run's within 3 %."""
    left, right, true_right, texture = _turned_about_y()
    poses = np.tile(np.eye(4), (2, 1, 1))
    poses[1, :3, :3] = Rotation.from_euler("y", -2.0, degrees=True).as_matrix()
    poses[1, :3, 3] = [0.07, 0.01, 0.04]
    frames = [_seen_from(T, left, true_right, texture) for T in poses]
    reference, ok_ref = stereo_depth(rectify(left, true_right, min_depth_m=0.5), *frames[0])
    pair, check = self_check(left, right, frames, min_depth_m=0.5, T_world_device=poses)
    assert check.metric_points > 100, check
    assert abs(check.disparity_offset_before_px) > 1.0, check
    assert abs(check.disparity_offset_after_px) < 0.3, check
    assert abs(check.correction_deg[1]) == pytest.approx(0.7, abs=0.1), check
    depth, ok = stereo_depth(pair, *frames[0])
    band = ok & ok_ref & (reference > 1.0) & (reference < 2.0)
    assert band.sum() > 1000
    assert np.median(np.abs(depth[band] - reference[band]) / reference[band]) < 0.03


def test_a_right_pair_is_left_alone_by_the_metric_check() -> None:
    """A correctly calibrated pair seen from two poses: the disparity offset is under the
    threshold and nothing is turned."""
    left, right, _, texture = _turned_about_y()
    poses = np.tile(np.eye(4), (2, 1, 1))
    poses[1, :3, 3] = [0.07, 0.01, 0.04]
    frames = [_seen_from(T, left, right, texture) for T in poses]
    _, check = self_check(left, right, frames, min_depth_m=0.5, T_world_device=poses)
    assert check.metric_points > 100, check
    assert abs(check.disparity_offset_before_px) < 0.3, check
    assert check.correction_deg == (0.0, 0.0, 0.0)
