"""Retargeting with the palm free to move a little: the robot hand is placed where its fingers
reach the human's contacts, not only where the fixed per-hand offset puts it.

The paper maps the MANO palm to the robot hand through a fixed offset (``T_palm_robot``) and
then matches fingertips; a hand whose fingers cannot reach those points from there (the Ability
hand: one flexion per finger, no abduction) ends centimetres off. Here the offset is the
start, and the robot hand frame may move by a correction C = [R | τ] (‖τ‖ ≤ ``max_shift_m``,
angle(R) ≤ ``max_turn_deg``). Alternating, a few rounds:

1. joints: q = argmin Σ_c w_c ρ(‖p_c(q) − C⁻¹ t_c‖)  (``solver.retarget``, targets in the moved frame);
2. palm: C = argmin Σ_c w_c ‖C p_c(q) − t_c‖² + λ Σ_a ‖C a − a‖²  (weighted Kabsch, closed form),

where the anchors a are the correspondence points of the open hand with weight λ each: they
pull the palm back toward the offset, so the correction is only as large as reaching the
contacts needs. The result's errors are measured against the original targets.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from hug_grasp.retarget.solver import RetargetResult, RobotHand, retarget


@dataclass(frozen=True)
class PalmFreedom:
    max_shift_m: float = 0.03
    max_turn_deg: float = 25.0
    anchor_weight: float = 0.02  # λ, relative to the correspondences' weights
    rounds: int = 5


def weighted_kabsch(p: np.ndarray, t: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotations (B, 3, 3) and translations (B, 3) minimising Σ w ‖R p + τ − t‖² per batch row,
    for points p, t (B, M, 3) and weights w (M,)."""
    w = w / w.sum()
    pc = (w[None, :, None] * p).sum(1)
    tc = (w[None, :, None] * t).sum(1)
    H = np.einsum("m,bmi,bmj->bij", w, p - pc[:, None], t - tc[:, None])
    U, _, Vt = np.linalg.svd(H)
    d = np.sign(np.linalg.det(Vt.transpose(0, 2, 1) @ U.transpose(0, 2, 1)))
    D = np.tile(np.eye(3), (len(p), 1, 1))
    D[:, 2, 2] = d
    R = Vt.transpose(0, 2, 1) @ D @ U.transpose(0, 2, 1)
    return R, tc - np.einsum("bij,bj->bi", R, pc)


def _limit(R: np.ndarray, tau: np.ndarray, freedom: PalmFreedom) -> tuple[np.ndarray, np.ndarray]:
    rotvec = Rotation.from_matrix(R).as_rotvec()
    angle = np.linalg.norm(rotvec, axis=1, keepdims=True)
    rotvec *= np.minimum(1.0, np.radians(freedom.max_turn_deg) / np.maximum(angle, 1e-12))
    shift = np.linalg.norm(tau, axis=1, keepdims=True)
    tau = tau * np.minimum(1.0, freedom.max_shift_m / np.maximum(shift, 1e-12))
    return Rotation.from_rotvec(rotvec).as_matrix(), tau


def retarget_palm_free(
    hand: RobotHand, targets: np.ndarray, freedom: PalmFreedom = PalmFreedom()
) -> tuple[RetargetResult, np.ndarray]:
    """Joint angles and the palm correction C (B, 4, 4), in the robot hand frame of the fixed
    offset: the robot hand then sits at ``T_robot · C``."""
    t = np.asarray(targets, np.float64)
    b = len(t)
    anchors = hand.points(hand.config.open[None])[0]  # (L, 3): the open hand's own points
    weights = np.concatenate([hand.weights, np.full(len(anchors), freedom.anchor_weight)])
    R, tau = np.tile(np.eye(3), (b, 1, 1)), np.zeros((b, 3))
    q0 = None
    for _ in range(freedom.rounds):
        local = np.einsum("bji,blj->bli", R, t - tau[:, None])  # C⁻¹ t
        result = retarget(hand, local, q0=q0)
        q0 = result.q
        p = hand.points(result.q)
        pairs_p = np.concatenate([p, np.broadcast_to(anchors, (b, *anchors.shape))], 1)
        pairs_t = np.concatenate([t, np.broadcast_to(anchors, (b, *anchors.shape))], 1)
        R, tau = _limit(*weighted_kabsch(pairs_p, pairs_t, weights), freedom)
    local = np.einsum("bji,blj->bli", R, t - tau[:, None])
    result = retarget(hand, local, q0=q0)
    moved = np.einsum("bij,blj->bli", R, hand.points(result.q)) + tau[:, None]
    result.error_m = np.linalg.norm(moved - t, axis=-1)
    C = np.tile(np.eye(4), (b, 1, 1))
    C[:, :3, :3], C[:, :3, 3] = R, tau
    return result, C
