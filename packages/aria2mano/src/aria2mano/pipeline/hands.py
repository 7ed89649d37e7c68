"""Hand tracking resampled onto a camera's frames, in OpenPose order and the world frame."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aria2mano.hand.landmarks import OPENPOSE_FROM_ARIA
from aria2mano.io.mps import HandTracking, Trajectory

MAX_GAP_NS = 50_000_000  # a tracking row further than 50 ms from a frame does not describe it


@dataclass(frozen=True)
class FrameHands:
    """Per camera frame (N): ``landmarks`` (N, 2, 21, 3) world frame, OpenPose order, NaN where
    absent (thumb CMC always: Aria has no partner); ``tracked`` (N, 2) for left, right."""

    landmarks: np.ndarray
    tracked: np.ndarray

    def valid(self, side: int) -> np.ndarray:
        """(N, 21) landmarks present for one side (0 left, 1 right)."""
        return np.asarray(np.isfinite(self.landmarks[:, side]).all(-1))


def hands_at(frames_ns: np.ndarray, hands: HandTracking, traj: Trajectory) -> FrameHands:
    row = np.clip(np.searchsorted(hands.t_ns, frames_ns), 1, len(hands.t_ns) - 1)
    row = np.where(
        np.abs(hands.t_ns[row - 1] - frames_ns) < np.abs(hands.t_ns[row] - frames_ns), row - 1, row
    )
    close = np.abs(hands.t_ns[row] - frames_ns) <= MAX_GAP_NS
    tracked = (hands.confidence[row] > 0) & close[:, None]
    aria = hands.landmarks[row]  # (N, 2, 21, 3) device frame
    op = np.full(aria.shape, np.nan)
    op[:, :, list(OPENPOSE_FROM_ARIA)] = aria[:, :, :20]
    T = traj.at(hands.t_ns[row])  # device pose when the hand was tracked
    world = np.einsum("nij,nskj->nski", T[:, :3, :3], op) + T[:, None, None, :3, 3]
    world[~tracked] = np.nan
    return FrameHands(world, tracked)
