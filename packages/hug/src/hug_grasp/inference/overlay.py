"""The picture of a prediction: each grasp's hand skeleton projected onto the RGB image."""

from __future__ import annotations

import cv2
import numpy as np

# OpenPose hand skeleton: the wrist to each finger's four landmarks.
BONES = [
    (0, 1),
    (1, 2),
    (2, 3),
    (3, 4),
    (0, 5),
    (5, 6),
    (6, 7),
    (7, 8),
    (0, 9),
    (9, 10),
    (10, 11),
    (11, 12),
    (0, 13),
    (13, 14),
    (14, 15),
    (15, 16),
    (0, 17),
    (17, 18),
    (18, 19),
    (19, 20),
]


def project(points: np.ndarray, K: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(..., 3) camera-frame points -> (..., 2) pixels and a mask of points in front of the camera."""
    z = points[..., 2]
    front = z > 1e-6
    z = np.where(front, z, 1.0)
    uv = np.stack([K[0, 0] * points[..., 0] / z + K[0, 2], K[1, 1] * points[..., 1] / z + K[1, 2]], -1)
    return uv, front


def grasp_colours(n: int) -> np.ndarray:
    """(n, 3) BGR colours, one hue per grasp."""
    hues = np.linspace(0, 160, max(n, 1), endpoint=False).astype(np.uint8)[:n]
    hsv = np.stack([hues, np.full(n, 220, np.uint8), np.full(n, 255, np.uint8)], 1)[None]
    return cv2.cvtColor(hsv, cv2.COLOR_HSV2BGR)[0]


def draw_overlay(
    rgb: np.ndarray, K: np.ndarray, landmarks: np.ndarray, click: tuple[int, int], best_first: bool = False
) -> np.ndarray:
    """An RGB image with the (N, 21, 3) camera-frame landmarks of N grasps drawn as skeletons,
    one colour each (the first drawn thick and green when ``best_first``), and the click."""
    image = cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)
    faded = (image * 0.7).astype(np.uint8)  # the hands stand out on a dimmed frame
    n = len(landmarks)
    colours = grasp_colours(n)
    scale = 16  # sub-pixel drawing: cv2 shifts coordinates by 4 bits
    for k in reversed(range(n)):  # the first grasp ends on top
        uv, front = project(landmarks[k], K)
        best = best_first and k == 0
        colour = (60, 220, 60) if best else tuple(int(c) for c in colours[k])
        thickness = 3 if best else 1
        for a, b in BONES:
            if front[a] and front[b] and np.isfinite(uv[[a, b]]).all() and np.abs(uv[[a, b]]).max() < 1e5:
                cv2.line(
                    faded,
                    tuple((uv[a] * scale).astype(int)),
                    tuple((uv[b] * scale).astype(int)),
                    colour,
                    thickness,
                    cv2.LINE_AA,
                    shift=4,
                )
        for j in (0, 4, 8, 12, 16, 20):
            if front[j] and np.abs(uv[j]).max() < 1e5:
                cv2.circle(
                    faded,
                    tuple((uv[j] * scale).astype(int)),
                    3 * scale // 2 if best else scale,
                    colour,
                    -1,
                    cv2.LINE_AA,
                    shift=4,
                )
    u, v = click
    cv2.drawMarker(faded, (u, v), (0, 0, 255), cv2.MARKER_CROSS, 18, 2, cv2.LINE_AA)
    return cv2.cvtColor(faded, cv2.COLOR_BGR2RGB)
