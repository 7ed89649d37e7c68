"""Pictures of posed hands: shaded mesh, skeleton and landmarks, drawn with matplotlib."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from aria2mano.io.atomic import atomic_path

# OpenPose-21 bones, for drawing the skeleton.
_BONES = [(0, 1), (1, 2), (2, 3), (3, 4)] + [
    (a, b)
    for f in range(4)
    for a, b in [(0, 5 + 4 * f), (5 + 4 * f, 6 + 4 * f), (6 + 4 * f, 7 + 4 * f), (7 + 4 * f, 8 + 4 * f)]
]
_FINGER_COLOURS = ["#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e"]
_SKIN = np.array([0.93, 0.76, 0.64])


def _display_frame(p: np.ndarray) -> np.ndarray:
    """MANO frame (fingers -x, palm -y) -> plot frame with the fingers pointing up."""
    return np.stack([p[..., 2], p[..., 1], -p[..., 0]], -1)


def draw_hands(
    panels: Sequence[tuple[str, np.ndarray, np.ndarray, np.ndarray]],
    path: str | Path,
    view: tuple[float, float] = (15.0, -60.0),
) -> None:
    """Draw one panel per (title, vertices (778, 3), faces (F, 3), landmarks (21, 3)) to a PNG.

    The image is written to a temporary name and renamed, so it is never half-written.
    """
    fig = plt.figure(figsize=(4.2 * len(panels), 4.8), dpi=110)
    light = np.array([0.3, -0.6, 0.75])
    light /= np.linalg.norm(light)
    # One scale for all panels so the poses compare at a glance.
    half = max((_display_frame(v).max(0) - _display_frame(v).min(0)).max() for _, v, _, _ in panels) / 2
    for k, (title, verts, faces, landmarks) in enumerate(panels):
        ax = fig.add_subplot(1, len(panels), k + 1, projection="3d")
        v, lm = _display_frame(verts), _display_frame(landmarks)
        tri = v[faces]
        normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        normals /= np.linalg.norm(normals, axis=1, keepdims=True) + 1e-12
        shade = 0.35 + 0.65 * np.abs(normals @ light)
        colours = np.clip(shade[:, None] * _SKIN, 0, 1)
        ax.add_collection3d(Poly3DCollection(tri, facecolors=colours, edgecolors="none", alpha=0.55))
        for bone, (a, b) in enumerate(_BONES):
            c = "k" if bone < 0 else _FINGER_COLOURS[bone // 4]
            ax.plot(*np.stack([lm[a], lm[b]]).T, color=c, lw=2.0)
        ax.scatter(*lm.T, color="k", s=10, depthshade=False)
        centre = (v.max(0) + v.min(0)) / 2
        for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre, strict=True):
            setter(c - half, c + half)
        ax.set_box_aspect((1, 1, 1))
        ax.view_init(*view)
        ax.set_title(title)
        ax.set_axis_off()
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
