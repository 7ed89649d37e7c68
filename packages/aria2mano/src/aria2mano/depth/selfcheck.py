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
   (the view direction) move rows; a turn about the y axis changes disparities, not rows, and is
   left to step 4. The **residual** is the row offset that this rotation explains, 90th
   percentile over the matches, in pixels: what is systematic, not the matching noise
   (``noise_px``, the median offset it leaves).
3. **Refinement** (residual above ``threshold_px``): the right camera's calibration is turned by
   C = R_right E R_rightᵀ (its own frame), the pair rectified again and the residual measured
   again on the same frames.
4. **The metric check** (when the frames' device poses are given, i.e. the trajectory): a turn
   θ about the rectified y axis adds about f·θ to every disparity, so depth is wrong by a factor
   that grows with distance (0.7° on Aria's front pair: 15 % at 1.5 m) while the rows stay
   aligned. The head's own motion is a second, metric baseline: features of the rectified left
   view matched between two frames whose device moved ≥ ``min_motion_m`` are triangulated with
   the trajectory's poses (static scene points; a point whose two rays miss each other by more
   than ``max_reprojection_px`` is dropped, which drops most moving hands and objects), then
   found in the same frame's right view. The **disparity offset** is the median of measured −
   metric disparity (px); θ is fitted to put every right feature on the column its metric point
   projects to (robust least squares), and above ``threshold_px`` the right camera is turned by
   it as in step 3 and the offset measured again.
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
    min_motion_m: float = 0.03  # the metric check pairs frames whose device moved this much
    min_parallax_deg: float = 1.0  # ... and keeps points whose two rays differ this much
    max_reprojection_px: float = 0.7  # ... and whose two rays nearly meet (static points)


@dataclass(frozen=True)
class SelfCheck:
    residual_before_px: float | None  # None: too few matches to tell
    residual_after_px: float | None
    noise_px: float | None
    matches: int
    correction_deg: tuple[float, float, float]  # e about the rectified x, y, z axes (applied)
    disparity_offset_before_px: float | None = None  # step 4; None: no poses or too few points
    disparity_offset_after_px: float | None = None
    metric_points: int = 0

    def to_json(self) -> dict:
        def r(x):
            return None if x is None else round(float(x), 3)

        return {
            "residual_before_px": r(self.residual_before_px),
            "residual_after_px": r(self.residual_after_px),
            "noise_px": r(self.noise_px),
            "matches": self.matches,
            "correction_deg": [round(float(c), 4) for c in self.correction_deg],
            "disparity_offset_before_px": r(self.disparity_offset_before_px),
            "disparity_offset_after_px": r(self.disparity_offset_after_px),
            "metric_points": self.metric_points,
        }


def _orb_matches(a: np.ndarray, b: np.ndarray, p: SelfCheckParams) -> tuple[np.ndarray, np.ndarray]:
    """Sub-pixel positions (M, 2) in ``a`` and ``b`` of ORB features matched both ways, each
    patch of ``a`` tracked into ``b`` from its match."""
    orb = cv2.ORB.create(p.features)
    ka, da = orb.detectAndCompute(a, None)
    kb, db = orb.detectAndCompute(b, None)
    if da is None or db is None:
        return np.zeros((0, 2), np.float32), np.zeros((0, 2), np.float32)
    found = cv2.BFMatcher(cv2.NORM_HAMMING, crossCheck=True).match(da, db)
    if not found:
        return np.zeros((0, 2), np.float32), np.zeros((0, 2), np.float32)
    pa = np.array([ka[m.queryIdx].pt for m in found], np.float32)
    pb = np.array([kb[m.trainIdx].pt for m in found], np.float32)
    pb, ok, _ = cv2.calcOpticalFlowPyrLK(
        a, b, pa, pb.copy(), winSize=(15, 15), maxLevel=1, flags=cv2.OPTFLOW_USE_INITIAL_FLOW
    )
    ok = ok.ravel().astype(bool)
    return pa[ok], pb[ok]


def row_matches(
    pair: RectifiedPair, frames: list[tuple[np.ndarray, np.ndarray]], p: SelfCheckParams
) -> np.ndarray:
    """(N, 4) rectified pixels (u_left, v_left, u_right, v_right) of features matched in the
    raw ``frames`` (left, right images) after rectifying them with ``pair``."""
    rows = []
    for left, right in frames:
        pl, pr = _orb_matches(pair.remap(left, "left"), pair.remap(right, "right"), p)
        disparity, offset = pl[:, 0] - pr[:, 0], np.abs(pl[:, 1] - pr[:, 1])
        keep = (disparity >= 0) & (disparity <= pair.max_disparity + 16) & (offset <= p.max_offset_px)
        rows.append(np.c_[pl[keep], pr[keep]])
    return np.concatenate(rows).astype(np.float64) if rows else np.zeros((0, 4))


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


def metric_matches(
    pair: RectifiedPair,
    frames: list[tuple[np.ndarray, np.ndarray]],
    T_world_device: np.ndarray,
    min_depth_m: float,
    p: SelfCheckParams,
) -> np.ndarray:
    """(N, 7): rectified left pixel (u, v) of a static point, its right pixel (u_r, v_r) in the
    same frame, and its position X (3) in that frame's rectified left view, triangulated from
    the head's motion between two ``frames`` (device poses ``T_world_device`` (F, 4, 4))."""
    Kinv, f = np.linalg.inv(pair.K), pair.K[0, 0]
    lefts = [pair.remap(left, "left") for left, _ in frames]
    T_world_rect = T_world_device @ pair.T_device_rect
    rows = []
    centres = T_world_rect[:, :3, 3]
    for a in range(len(frames)):
        right_a = pair.remap(frames[a][1], "right")
        # Each frame with the frame farthest from it: the longest metric baseline.
        b = int(np.argmax(np.linalg.norm(centres - centres[a], axis=1)))
        if np.linalg.norm(centres[b] - centres[a]) < p.min_motion_m:
            continue
        T_ab = np.linalg.inv(T_world_rect[a]) @ T_world_rect[b]
        pa, pb = _orb_matches(lefts[a], lefts[b], p)
        if len(pa) < p.min_matches:
            continue
        ra = np.c_[pa, np.ones(len(pa))] @ Kinv.T
        rb = np.c_[pb, np.ones(len(pb))] @ Kinv.T @ T_ab[:3, :3].T  # b's rays in a's frame
        # Midpoint triangulation: s ra − w rb = t_ab in the least-squares sense, per point.
        A = np.stack([ra, -rb], -1)  # (M, 3, 2)
        s, w = np.einsum("mij,mj->mi", np.linalg.pinv(A), np.broadcast_to(T_ab[:3, 3], ra.shape)).T
        X = 0.5 * (s[:, None] * ra + T_ab[:3, 3] + w[:, None] * rb)
        gap = np.linalg.norm(s[:, None] * ra - (T_ab[:3, 3] + w[:, None] * rb), axis=1)
        cos = np.einsum("mi,mi->m", ra, rb) / np.linalg.norm(ra, axis=1) / np.linalg.norm(rb, axis=1)
        keep = (
            (s > 0)
            & (w > 0)
            & (X[:, 2] > min_depth_m)
            & (f * gap / np.maximum(X[:, 2], 1e-9) < p.max_reprojection_px)
            & (cos < np.cos(np.radians(p.min_parallax_deg)))
        )
        if keep.sum() < p.min_matches:
            continue
        X, pa = X[keep], pa[keep]
        guess = np.c_[pa[:, 0] - f * pair.baseline_m / X[:, 2], pa[:, 1]].astype(np.float32)
        pr, ok, _ = cv2.calcOpticalFlowPyrLK(
            lefts[a], right_a, pa, guess, winSize=(15, 15), maxLevel=1, flags=cv2.OPTFLOW_USE_INITIAL_FLOW
        )
        ok = ok.ravel().astype(bool) & (np.abs(pr[:, 1] - pa[:, 1]) <= p.max_offset_px)
        rows.append(np.c_[pa[ok], pr[ok], X[ok]])
    return np.concatenate(rows).astype(np.float64) if rows else np.zeros((0, 7))


def fit_column_correction(pair: RectifiedPair, matches: np.ndarray) -> tuple[float, float]:
    """(θ, offset): the turn about the rectified y axis (rad) that puts each right feature on
    the column its metric point projects to in the right view, and the median disparity offset
    before it (measured − metric, px)."""
    K, f = pair.K, pair.K[0, 0]
    X = matches[:, 4:7] - np.array([pair.baseline_m, 0.0, 0.0])  # in the right rectified view
    metric_u = f * X[:, 0] / X[:, 2] + K[0, 2]
    q = np.c_[matches[:, 2:4], np.ones(len(matches))] @ np.linalg.inv(K).T

    def columns(theta: float) -> np.ndarray:
        r = q @ Rotation.from_rotvec([0.0, theta, 0.0]).as_matrix().T
        return f * r[:, 0] / r[:, 2] + K[0, 2]

    fit = least_squares(lambda x: columns(x[0]) - metric_u, np.zeros(1), loss="soft_l1", f_scale=0.5)
    return float(fit.x[0]), float(np.median(metric_u - matches[:, 2]))


def self_check(
    left: Camera,
    right: Camera,
    frames: list[tuple[np.ndarray, np.ndarray]],
    min_depth_m: float,
    *,
    params: SelfCheckParams | None = None,
    T_world_device: np.ndarray | None = None,
) -> tuple[RectifiedPair, SelfCheck]:
    """The pair to use (refined when its rows, or with the frames' device poses
    ``T_world_device`` (F, 4, 4) its disparities, are off) and what the check measured."""
    p = params or SelfCheckParams()
    pair = rectify(left, right, min_depth_m=min_depth_m)
    matches = row_matches(pair, frames, p)
    e = np.zeros(3)
    before = after = noise = None
    if len(matches) >= p.min_matches:
        e, before, noise = fit_row_correction(pair, matches)
        after = before
        if before > p.threshold_px:
            right = corrected_right(pair, right, e)
            pair = rectify(left, right, min_depth_m=min_depth_m)
            again = row_matches(pair, frames, p)
            after = fit_row_correction(pair, again)[1] if len(again) >= p.min_matches else None
        else:
            e = np.zeros(3)
    offset_before = offset_after = None
    points = 0
    if T_world_device is not None:
        T_world_device = np.asarray(T_world_device, np.float64)
        metric = metric_matches(pair, frames, T_world_device, min_depth_m, p)
        points = len(metric)
        if points >= p.min_matches:
            theta, offset_before = fit_column_correction(pair, metric)
            offset_after = offset_before
            if abs(offset_before) > p.threshold_px:
                turn = np.array([0.0, theta, 0.0])
                right = corrected_right(pair, right, turn)
                pair = rectify(left, right, min_depth_m=min_depth_m)
                again = metric_matches(pair, frames, T_world_device, min_depth_m, p)
                offset_after = fit_column_correction(pair, again)[1] if len(again) >= p.min_matches else None
                e = e + turn
    check = SelfCheck(
        before, after, noise, len(matches), tuple(np.degrees(e)), offset_before, offset_after, points
    )
    return pair, check
