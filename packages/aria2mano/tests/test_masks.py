"""The annotation mask finds the object's support under the click: an object on the floor beside
a table that fills more of the view than the floor does (the shape of the Gen 2 sample's box
beside a partition) is masked against the floor, not against the table."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from aria2mano.pipeline.masks import MaskParams, annotate, support_height, world_points

# Axis-aligned boxes of the scene, world frame (z up, metres): (min corner, max corner, label).
FLOOR = (np.array([-5.0, -5.0, -0.1]), np.array([5.0, 5.0, 0.0]), 1)
TABLE = (np.array([-1.5, -1.2, 0.72]), np.array([-0.02, 2.0, 0.75]), 2)  # a top, legs left out
BOX = (np.array([0.15, -0.1, 0.0]), np.array([0.45, 0.2, 0.3]), 3)
W, H = 320, 240


def camera() -> tuple[np.ndarray, np.ndarray]:
    """K and T_world_camera (OpenCV axes) of a camera 1.6 m up, looking down at the scene."""
    K = np.array([[220.0, 0, W / 2], [0, 220.0, H / 2], [0, 0, 1]])
    eye, target = np.array([0.1, -1.6, 1.6]), np.array([-0.3, 0.2, 0.4])
    z = (target - eye) / np.linalg.norm(target - eye)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, :3] = np.stack([x, np.cross(z, x), z], axis=1)
    T[:3, 3] = eye
    return K, T


def render(K: np.ndarray, T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Depth along the optical axis (H, W) and the label of what each pixel sees (slab method)."""
    u, v = np.meshgrid(np.arange(W, dtype=float), np.arange(H, dtype=float))  # pixel centres
    rays_cam = np.stack([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], np.ones_like(u)], -1)
    rays = rays_cam @ T[:3, :3].T
    origin = T[:3, 3]
    best, label = np.full((H, W), np.inf), np.zeros((H, W), int)
    for lo, hi, name in (FLOOR, TABLE, BOX):
        with np.errstate(divide="ignore", invalid="ignore"):
            t0, t1 = (lo - origin) / rays, (hi - origin) / rays
        near = np.nanmax(np.minimum(t0, t1), -1)
        far = np.nanmin(np.maximum(t0, t1), -1)
        hit = (near <= far) & (near > 0) & (near < best)
        best[hit], label[hit] = near[hit], name
    return np.where(np.isfinite(best), best, 0.0), label  # t along a ray with z_cam = 1 is depth


def test_the_support_is_the_surface_under_the_click() -> None:
    K, T = camera()
    depth, label = render(K, T)
    assert (label == TABLE[2]).sum() > (label == FLOOR[2]).sum()  # the table's height is the view's mode
    colours = np.array([[0, 0, 0], [90, 90, 90], [150, 100, 60], [200, 30, 30]], np.uint8)
    image = colours[label]
    top = np.array([0.3, 0.05, 0.3, 1.0])  # the box's top face, centre
    p = np.linalg.inv(T) @ top
    click = np.array([[K[0, 0] * p[0] / p[2] + K[0, 2], K[1, 1] * p[1] / p[2] + K[1, 2]]])
    params = MaskParams()
    world = world_points(depth, K, T)
    assert abs(support_height(world, depth > 0, None, params) - TABLE[1][2]) < 0.01  # the old rule
    assert abs(support_height(world, depth > 0, click[0], params)) < 0.01  # the floor under the box
    mask = annotate(image, depth, K, T, click, negative=np.zeros((0, 2)), params=params)
    truth = label == BOX[2]
    iou = (mask & truth).sum() / (mask | truth).sum()
    assert iou > 0.9, iou


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_windowed_mask_steps_equal_the_whole_frame(seed: int) -> None:
    """Closing and filling a splat, and GrabCut's initial labels, computed in the window around
    the mask give exactly the whole frame's result: on scattered blobs with holes, one touching
    the image's edge."""
    from aria2mano.pipeline.masks import close_and_fill, grabcut_seed

    rng = np.random.default_rng(seed)
    h, w = 480, 640
    yy, xx = np.mgrid[:h, :w]
    mask = np.zeros((h, w), bool)
    for cy, cx, r in [(rng.integers(60, 420), rng.integers(60, 580), rng.integers(15, 50)), (5, 300, 30)]:
        ring = (yy - cy) ** 2 + (xx - cx) ** 2
        mask |= (ring < r * r) & (ring > (r // 3) ** 2)  # a disc with a hole
    splat = mask & (rng.random((h, w)) < 0.4)  # points splatted sparsely over it
    assert np.array_equal(close_and_fill(splat), close_and_fill(splat, window=False))
    filled = close_and_fill(splat)
    win, labels = grabcut_seed(filled, 12)
    win_full, labels_full = grabcut_seed(filled, 12, window=False)
    assert win == win_full
    assert np.array_equal(labels, labels_full)
    assert (labels == cv2.GC_FGD).any()
    assert (labels == cv2.GC_PR_BGD).any()


def test_the_window_is_the_grown_bounding_box_of_the_mask() -> None:
    """``window_around`` (OpenCV's bounding rectangle) against the box of np.nonzero's pixels,
    grown and clipped to the image, on random sparse masks of random sizes."""
    from aria2mano.pipeline.masks import window_around

    rng = np.random.default_rng(0)
    for _ in range(200):
        h, w = (int(x) for x in rng.integers(1, 60, 2))
        mask = np.zeros((h, w), bool)
        mask[rng.integers(0, h, 3), rng.integers(0, w, 3)] = True
        k = int(rng.integers(0, 5))
        ys, xs = np.nonzero(mask)
        box = (
            slice(max(ys.min() - k, 0), min(ys.max() + k + 1, h)),
            slice(max(xs.min() - k, 0), min(xs.max() + k + 1, w)),
        )
        assert window_around(mask, k) == box


def test_an_object_that_depth_barely_sees_is_rejected_not_masked_as_a_speck() -> None:
    """Where depth holds only a few of the object's pixels (stereo on a flat or textureless
    object), the annotation mask cannot be propagated: the stage rejects the recording with
    ``tiny_mask`` instead of writing specks. The same object with its depth passes."""
    from aria2mano.pipeline.masks import check_object_region
    from aria2mano.pipeline.status import Rejected

    K, T = camera()
    depth, label = render(K, T)
    colours = np.array([[0, 0, 0], [90, 90, 90], [150, 100, 60], [200, 30, 30]], np.uint8)
    image = colours[label]
    p = np.linalg.inv(T) @ np.array([0.3, 0.05, 0.3, 1.0])
    u, v = K[0, 0] * p[0] / p[2] + K[0, 2], K[1, 1] * p[1] / p[2] + K[1, 2]
    params = MaskParams()
    seen = annotate(image, depth, K, T, np.array([[u, v]]), negative=np.zeros((0, 2)), params=params)
    check_object_region(seen, depth, params)  # the whole box has depth: no rejection

    sparse = depth.copy()
    ys, xs = np.nonzero(label == BOX[2])
    sparse[ys, xs] = 0.0
    iu, iv = round(u), round(v)
    sparse[iv - 1 : iv + 2, iu - 1 : iu + 2] = depth[iv - 1 : iv + 2, iu - 1 : iu + 2]  # 9 pixels left
    speck = annotate(image, sparse, K, T, np.array([[u, v]]), negative=np.zeros((0, 2)), params=params)
    assert speck.any()
    with pytest.raises(Rejected, match="only 9 pixels") as caught:
        check_object_region(speck, sparse, params)
    assert caught.value.reason == "tiny_mask"
    with pytest.raises(Rejected) as caught:
        check_object_region(np.zeros_like(speck), sparse, params)
    assert caught.value.reason == "empty_mask"
