"""A geometric score of predicted grasps against the observed depth (the paper's future work).

**score = −palm_m**: the mean distance, in metres, from the palm's five landmarks (the wrist
and the four finger MCPs) to the nearest observed point of the clicked object (the crop's
points off the support plane, ``perception/support.py``). Higher is better: a hand whose palm
sits at the object wraps it and holds when lifted; one that reaches it with the fingertips only
drops it. Two diagnostics come with it, not in the score:
- **contact_m**: ½ (thumb-tip distance + the smallest of the other fingertips' distances) to the
  observed surface points, as the benchmark's fingertip contact error;
- **penetration_m**: the deepest landmark lying *just behind* the observed surface along its
  camera ray (between ``tolerance_m`` and ``band_m`` behind).

How well it ranks, and the scores tried before it: docs/results_log.md, "The grasp a robot would
execute".
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

TIPS = (4, 8, 12, 16, 20)  # OpenPose fingertips: thumb, index, middle, ring, pinky
PALM = (0, 5, 9, 13, 17)  # OpenPose wrist and index, middle, ring, pinky MCPs


@dataclass(frozen=True)
class GeometricScore:
    score: float
    palm_m: float
    contact_m: float
    penetration_m: float

    def to_json(self) -> dict:
        return asdict(self)


def observed_points(depth: np.ndarray, K: np.ndarray) -> np.ndarray:
    """(H, W) metres -> (P, 3) camera-frame points of the valid pixels."""
    v, u = np.nonzero(depth > 0)
    z = depth[v, u].astype(np.float64)
    return np.stack([(u - K[0, 2]) / K[0, 0] * z, (v - K[1, 2]) / K[1, 1] * z, z], 1)


def nearest_distances(queries: np.ndarray, points: np.ndarray, chunk: int = 65536) -> np.ndarray:
    """Distance from each of Q query points (Q, 3) to its nearest of P points (P, 3), exactly, by
    brute force: for a few dozen fingertips this is faster than building a k-d tree, and keeps
    SciPy's spatial module (a third of a second to import) off ``hug predict``'s path.
    |q − p|² = |q|² − 2 q·p + |p|² in float64: at hand-to-camera scale (≲ 10 m) its rounding is
    under a micrometre."""
    q = np.asarray(queries, np.float64)
    best = np.full(len(q), np.inf)
    for start in range(0, len(points), chunk):
        p = np.asarray(points[start : start + chunk], np.float64)
        d2 = (q * q).sum(1)[:, None] - 2.0 * q @ p.T + (p * p).sum(1)[None, :]
        best = np.minimum(best, d2.min(1))
    return np.sqrt(np.maximum(best, 0.0))


def geometric_scores(
    landmarks: np.ndarray,
    depth: np.ndarray,
    K: np.ndarray,
    object_points: np.ndarray,
    *,
    tolerance_m: float = 0.005,
    band_m: float = 0.03,
) -> list[GeometricScore]:
    """Scores of N grasps given their (N, 21, 3) camera-frame landmarks, the frame's depth and
    K, and the clicked object's observed points (P, 3), camera frame."""
    n = len(landmarks)
    palm = nearest_distances(landmarks[:, PALM].reshape(-1, 3), object_points).reshape(n, len(PALM)).mean(1)
    tips = landmarks[:, TIPS].reshape(-1, 3)
    tip_d = nearest_distances(tips, observed_points(depth, K)).reshape(n, len(TIPS))
    contact = 0.5 * (tip_d[:, 0] + tip_d[:, 1:].min(1))
    h, w = depth.shape
    z = landmarks[..., 2]
    safe_z = np.where(z > 1e-6, z, 1.0)
    u = np.round(K[0, 0] * landmarks[..., 0] / safe_z + K[0, 2]).astype(int)
    v = np.round(K[1, 1] * landmarks[..., 1] / safe_z + K[1, 2]).astype(int)
    seen = (z > 1e-6) & (u >= 0) & (u < w) & (v >= 0) & (v < h)
    surface = np.where(seen, depth[np.clip(v, 0, h - 1), np.clip(u, 0, w - 1)], 0.0)
    behind = np.where(seen & (surface > 0), z - surface, 0.0)
    inside = np.where((behind > tolerance_m) & (behind < band_m), behind, 0.0)
    penetration = inside.max(1)
    return [
        GeometricScore(float(-m), float(m), float(c), float(p))
        for m, c, p in zip(palm, contact, penetration, strict=True)
    ]
