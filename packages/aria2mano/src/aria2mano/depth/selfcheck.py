"""Stereo self-check: do the rectified rows of the pair really align, and if not, fix the pair.

A correct calibration puts a scene point on the same row of both rectified images. A right
camera whose true orientation differs from its calibration by a small rotation shows up as a
row offset between matched features (0.7° is about 2 px on Aria's front pair). The check:

1. **Matches.** ORB features of the rectified left and right images of a few frames, matched
   both ways (cross-check), tracked to sub-pixel positions, kept where the disparity is in range
   and the row offset under ``max_offset_px``.
2. **The rows' misalignment.** The true rectified ray of a right feature is E q, with q its ray
   in the (wrong) rectified right view and E = exp([e]×) a small rotation in rectified axes; e
   is fitted to put every right feature on its left partner's row (robust least squares). Only
   rotations about the rectified x axis (the baseline: a pitch between the cameras) and z axis
   (the view direction) move rows; a turn about the y axis changes disparities, not rows, so it
   cannot be seen here and is left at 0 (its depth error stays: a metric cue, such as points of
   known depth, would be needed). The **residual** is the row offset that this rotation
   explains, 90th percentile over the matches, in pixels: what is systematic, not the matching
   noise (``noise_px``, the median offset it leaves).
3. **Refinement** (residual above ``threshold_px``): the right camera's calibration is turned by
   C = R_right E R_rightᵀ (its own frame), the pair rectified again and the residual measured
   again on the same frames.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import cv2
import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from aria2mano.depth.stereo import RectifiedPair, rectify
from aria2mano.geometry.cameras import Camera


@dataclass(frozen=True)
class SelfCheckParams:
    threshold_px: float = 0.3  # refine above this residual (the depth stage warns above it after)
    max_offset_px: float = 8.0  # matches farther off a row are outliers
    features: int = 2000
    min_matches: int = 30


@dataclass(frozen=True)
class SelfCheck:
    residual_before_px: float | None  # None: too few matches to tell
    residual_after_px: float | None
    noise_px: float | None
    matches: int
    correction_deg: tuple[float, float, float]  # e about the rectified x, y, z axes (applied)

    def to_json(self) -> dict:
        def r(x):
            return None if x is None else round(float(x), 3)

        return {
            "residual_before_px": r(self.residual_before_px),
            "residual_after_px": r(self.residual_after_px),
            "noise_px": r(self.noise_px),
            "matches": self.matches,
            "correction_deg": [round(float(c), 4) for c in self.correction_deg],
        }


def row_matches(
    pair: RectifiedPair, frames: list[tuple[np.ndarray, np.ndarray]], p: SelfCheckParams
) -> np.ndarray:
    """(N, 4) rectified pixels (u_left, v_left, u_right, v_right) of features matched in the
    raw ``frames`` (left, right images) after rectifying them with ``pair``."""
    orb = cv2.ORB_create(p.features)
    matcher = cv2.BFMatcher(cv2.NORM_HAMMING, crossCheck=True)
    rows = []
    for left, right in frames:
        lr, rr = pair.remap(left, "left"), pair.remap(right, "right")
        kl, dl = orb.detectAndCompute(lr, None)
        kr, dr = orb.detectAndCompute(rr, None)
        if dl is None or dr is None:
            continue
        found = matcher.match(dl, dr)
        if not found:
            continue
        pl = np.float32([kl[m.queryIdx].pt for m in found])
        pr = np.float32([kr[m.trainIdx].pt for m in found])
        # ORB's keypoints sit on pyramid pixels: track each left patch into the right image from
        # its match, for sub-pixel positions.
        pr, ok, _ = cv2.calcOpticalFlowPyrLK(
            lr, rr, pl, pr.copy(), winSize=(15, 15), maxLevel=1, flags=cv2.OPTFLOW_USE_INITIAL_FLOW
        )
        for (ul, vl), (ur, vr), good in zip(pl, pr, ok.ravel(), strict=True):
            if good and 0 <= ul - ur <= pair.max_disparity + 16 and abs(vl - vr) <= p.max_offset_px:
                rows.append((ul, vl, ur, vr))
    return np.asarray(rows, np.float64).reshape(-1, 4)


def fit_row_correction(pair: RectifiedPair, matches: np.ndarray) -> tuple[np.ndarray, float, float]:
    """(e, residual, noise): the rotation vector e (rectified axes; e_y = 0) that puts the right
    features on their left partners' rows, the row offset it explains (90th percentile, px)
    and the median offset left after it (px)."""
    q = np.c_[matches[:, 2:4], np.ones(len(matches))] @ np.linalg.inv(pair.K).T  # right rays

    def rows(e: np.ndarray) -> np.ndarray:  # the right features' rows, rays turned by exp([e]×)
        r = q @ Rotation.from_rotvec(e).as_matrix().T
        return pair.K[1, 1] * r[:, 1] / r[:, 2] + pair.K[1, 2]

    fit = least_squares(
        lambda x: rows(np.array([x[0], 0.0, x[1]])) - matches[:, 1], np.zeros(2), loss="soft_l1", f_scale=0.5
    )
    e = np.array([fit.x[0], 0.0, fit.x[1]])
    explained = np.abs(rows(e) - matches[:, 3])
    return e, float(np.percentile(explained, 90)), float(np.median(np.abs(fit.fun)))


def corrected_right(pair: RectifiedPair, right: Camera, e: np.ndarray) -> Camera:
    """The right camera turned by C = R_right E R_rightᵀ in its own frame."""
    C = pair.R_right @ Rotation.from_rotvec(e).as_matrix() @ pair.R_right.T
    T = right.T_device_camera.copy()
    T[:3, :3] = T[:3, :3] @ C
    return replace(right, T_device_camera=T)


def self_check(
    left: Camera,
    right: Camera,
    frames: list[tuple[np.ndarray, np.ndarray]],
    min_depth_m: float,
    params: SelfCheckParams | None = None,
) -> tuple[RectifiedPair, SelfCheck]:
    """The pair to use (refined when its rows do not align) and what the check measured."""
    p = params or SelfCheckParams()
    pair = rectify(left, right, min_depth_m=min_depth_m)
    matches = row_matches(pair, frames, p)
    if len(matches) < p.min_matches:
        return pair, SelfCheck(None, None, None, len(matches), (0.0, 0.0, 0.0))
    e, before, noise = fit_row_correction(pair, matches)
    if before <= p.threshold_px:
        return pair, SelfCheck(before, before, noise, len(matches), (0.0, 0.0, 0.0))
    refined = rectify(left, corrected_right(pair, right, e), min_depth_m=min_depth_m)
    again = row_matches(refined, frames, p)
    after = fit_row_correction(refined, again)[1] if len(again) >= p.min_matches else None
    return refined, SelfCheck(before, after, noise, len(matches), tuple(np.degrees(e)))
