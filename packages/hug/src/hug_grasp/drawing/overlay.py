"""The picture of a prediction: the first grasps' hand skeletons projected onto the RGB image,
beside a zoom on them, with a legend (``hug predict`` writes it as overlay.png)."""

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


# The grasps every picture and the .glb scene show: the first SHOWN, one colour each by rank
# (RGB 0..1): green for the first (the best when ranked), then orange and blue.
SHOWN = 3
RANK_RGB = ((0.24, 0.80, 0.30), (0.95, 0.55, 0.15), (0.25, 0.50, 0.95))
RANK_BGR = tuple(tuple(round(255 * c) for c in rgb[::-1]) for rgb in RANK_RGB)
MIN_SHORT_SIDE = 480  # the overlay's height: the frame and a zoom on the hands, side by side


def legend_lines(n: int, scores: list | None) -> list[str]:
    """One label per shown grasp: its rank and the palm's distance to the object when ranked."""
    shown = min(n, SHOWN)
    if scores is None:
        return [f"sample {k + 1}" for k in range(shown)]
    return [
        f"{k + 1}{' best' if k == 0 else ''}: palm {100 * scores[k].palm_m:.1f} cm from the object"
        for k in range(shown)
    ]


def draw_legend(image: np.ndarray, lines: list[str], footer: str, scale: float = 1.0) -> None:
    """A white box at the top left: a colour swatch and a label per line, then ``footer`` (BGR, in place)."""
    font, size = cv2.FONT_HERSHEY_SIMPLEX, 0.5 * scale
    step = int(22 * scale)
    width = max(cv2.getTextSize(s, font, size, 1)[0][0] for s in [*lines, footer]) + int(40 * scale)
    height = step * (len(lines) + 1) + int(8 * scale)
    box = image[:height, :width]
    box[:] = (0.25 * box + 0.75 * 255).astype(np.uint8)
    for k, text in enumerate(lines):
        y = int(8 * scale) + step * k
        cv2.rectangle(image, (int(8 * scale), y + 2), (int(24 * scale), y + step - 6), RANK_BGR[k], -1)
        cv2.putText(image, text, (int(32 * scale), y + step - 8), font, size, (30, 30, 30), 1, cv2.LINE_AA)
    y = int(8 * scale) + step * len(lines)
    cv2.putText(image, footer, (int(8 * scale), y + step - 8), font, size * 0.9, (80, 80, 80), 1, cv2.LINE_AA)


def _draw_hands(image: np.ndarray, pixels: list[np.ndarray], fronts: list[np.ndarray], width: int) -> None:
    """Skeletons (in place, BGR) from each shown hand's (21, 2) pixels, the first on top."""
    scale = 16  # sub-pixel drawing: cv2 shifts coordinates by 4 bits
    for k in reversed(range(len(pixels))):
        uv, front, colour = pixels[k], fronts[k], RANK_BGR[k]
        ok = front & np.isfinite(uv).all(1) & (np.abs(uv).max(1) < 1e5)  # an untrained model strays
        for a, b in BONES:
            if ok[a] and ok[b]:
                pa, pb = (tuple((uv[j] * scale).astype(int)) for j in (a, b))
                cv2.line(image, pa, pb, colour, width + (k == 0), cv2.LINE_AA, shift=4)
        for j in (0, 4, 8, 12, 16, 20):
            if ok[j]:
                radius = (width + 1 + (k == 0)) * scale
                cv2.circle(
                    image, tuple((uv[j] * scale).astype(int)), radius, colour, -1, cv2.LINE_AA, shift=4
                )


def draw_overlay(
    rgb: np.ndarray,
    K: np.ndarray,
    landmarks: np.ndarray,
    click: tuple[int, int],
    best_first: bool = False,
    *,
    scores: list | None = None,
    size: int = MIN_SHORT_SIDE,
) -> np.ndarray:
    """An RGB picture of the first ``SHOWN`` of the (N, 21, 3) camera-frame grasps as hand
    skeletons in their rank colours: left, the whole frame ``size`` pixels high; right, a
    ``size`` x ``size`` zoom on the hands and the click (its window outlined on the left), with
    a legend (rank, and the palm's distance to the object when ``scores`` rank them). The click
    is a red cross."""
    image = (cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR) * 0.7).astype(np.uint8)  # hands stand out dimmed
    h, w = image.shape[:2]
    n = min(len(landmarks), SHOWN)
    projected = [project(landmarks[k], K) for k in range(n)]
    click_uv = np.asarray(click, np.float64)
    # The zoom window: a square around the click and the hands' pixels in the image, padded.
    seen = [uv[f & np.isfinite(uv).all(1)] for uv, f in projected]
    corners = np.concatenate([click_uv[None], *seen]) if n else click_uv[None]
    corners = np.clip(corners, [0, 0], [w - 1, h - 1])
    centre = (corners.min(0) + corners.max(0)) / 2
    side = float(np.clip(1.4 * (corners.max(0) - corners.min(0)).max(), 48, min(h, w)))
    x0, y0 = (np.clip(centre - side / 2, 0, [w - side, h - side])).astype(float)

    def panel(zoom: float, origin: np.ndarray, out_size: tuple[int, int]) -> np.ndarray:
        """The image resampled so that pixel x maps to (x + ½ − origin) · zoom − ½, hands drawn."""
        M = np.array([[zoom, 0, (0.5 - origin[0]) * zoom - 0.5], [0, zoom, (0.5 - origin[1]) * zoom - 0.5]])
        out = cv2.warpAffine(image, M, out_size, flags=cv2.INTER_CUBIC, borderValue=(245, 245, 245))
        to = lambda uv: (uv + 0.5 - origin) * zoom - 0.5
        _draw_hands(out, [to(uv) for uv, _ in projected], [f for _, f in projected], 2 if zoom > 2 else 1)
        c = to(click_uv)
        cv2.drawMarker(out, (round(c[0]), round(c[1])), (0, 0, 255), cv2.MARKER_CROSS, 22, 2, cv2.LINE_AA)
        return out

    full_zoom = size / h
    full = panel(full_zoom, np.zeros(2), (round(w * full_zoom), size))
    a = (np.array([x0, y0]) + 0.5) * full_zoom - 0.5
    b = (np.array([x0, y0]) + side + 0.5) * full_zoom - 0.5
    cv2.rectangle(full, tuple(np.round(a).astype(int)), tuple(np.round(b).astype(int)), (255, 255, 255), 1)
    zoomed = panel(size / side, np.array([x0, y0]), (size, size))
    ranked = "ranked best first" if best_first else "in sampling order"
    footer = f"{n} of {len(landmarks)} grasps, {ranked}; zoom x{size / side:.1f}"
    draw_legend(zoomed, legend_lines(len(landmarks), scores if best_first else None), footer, scale=0.8)
    picture = np.concatenate([full, np.full((size, 4, 3), 255, np.uint8), zoomed], 1)
    return cv2.cvtColor(picture, cv2.COLOR_BGR2RGB)
