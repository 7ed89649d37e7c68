"""``hug retarget``: MANO grasps (hug.grasps) -> robot joint targets, wrist and pre-grasp poses."""

from __future__ import annotations

from typing import cast

import numpy as np

from hug_grasp.errors import InputError
from hug_grasp.io.canonical_hand import CanonicalHand
from hug_grasp.io.grasps import Grasps
from hug_grasp.io.robot_grasps import RobotGrasps
from hug_grasp.retarget.mano import pregrasp_poses, robot_poses, robot_targets
from hug_grasp.retarget.palm import retarget_palm_free
from hug_grasp.retarget.solver import RetargetResult, RobotHand, retarget

PALM_MODES = ("fixed", "free")


def _solve_sequence(robot: RobotHand, targets: np.ndarray, alpha: float) -> RetargetResult:
    """Frame by frame, each warm-started from the last, then low-pass filtered
    (q ← q + α (q_new − q)) as teleoperation retargeters do; α = 1 keeps the raw solutions."""
    rows, q_prev = [], None
    for k in range(len(targets)):
        res = retarget(robot, targets[k : k + 1], q0=q_prev)
        if q_prev is not None and alpha < 1:
            res.q = q_prev + alpha * (res.q - q_prev)
        q_prev = res.q
        rows.append(res)
    q = np.concatenate([r.q for r in rows])
    errors = np.linalg.norm(robot.points(q) - targets, axis=-1)
    return RetargetResult(
        q, robot.full(q), errors, np.array([r.cost[0] for r in rows]), max(r.iterations for r in rows)
    )


def retarget_grasps(
    grasps: Grasps,
    hand: CanonicalHand,
    robot: RobotHand,
    *,
    max_error_m: float = 0.02,
    sequence: bool = False,
    alpha: float = 1.0,
    palm: str | None = None,
) -> RobotGrasps:
    """Retarget every grasp (a batch, or a sequence with warm start and smoothing). ``palm``
    "fixed" keeps the robot hand at the fixed per-hand offset from the MANO palm (fingertip
    matching); "free" lets it move by up to 3 cm and 25° so its fingers reach the contacts
    (``retarget.palm``). By default a batch is "free" (on the experiment benchmark's val oracle
    grasps it holds 52.0 against 31.0 % on the Ability hand, 53.7 against 51.0 % on WUJI) and a
    sequence "fixed" (a moving palm would jitter between frames)."""
    if palm is None:
        palm = "fixed" if sequence else "free"
    if palm not in PALM_MODES:
        raise InputError(f"palm: expected one of {', '.join(PALM_MODES)}, got {palm!r}", param="palm")
    if palm == "free" and sequence:
        raise InputError(
            "palm free: not with sequence (a moving palm would jitter between frames)", param="palm"
        )
    config = robot.config
    if grasps.hand_checksum and grasps.hand_checksum != hand.checksum:
        raise InputError(
            f"{hand.path}: the grasps were made for hand {grasps.hand_checksum[:12]}, not for this one "
            f"({hand.checksum[:12]})"
        )
    if not len(grasps):
        raise InputError("grasps: the file holds no grasp", param="grasps")
    if grasps.side != config.side:
        raise InputError(
            f"robot hand {config.name}: a {config.side} hand cannot take {grasps.side}-hand grasps"
        )
    T_robot, T_pre = robot_poses(grasps, hand, config)
    targets = robot_targets(grasps, T_robot, config)
    if palm == "free":
        result, correction = retarget_palm_free(robot, targets)
        T_robot = T_robot @ correction
        T_pre = pregrasp_poses(T_robot, config)  # the same offset from the moved hand
    else:
        result = _solve_sequence(robot, targets, alpha) if sequence else retarget(robot, targets)
    tips = [robot.links.index(link) for link in config.tip_links.values()]
    tip_error = result.error_m[:, tips]
    return RobotGrasps(
        robot=config.name,
        joint_names=config.joints,
        q=result.q,
        q_pregrasp=np.broadcast_to(config.open, result.q.shape).copy(),
        T_robot=T_robot,
        T_pregrasp=T_pre,
        tip_error_m=tip_error,
        reachable=cast(np.ndarray, (tip_error <= max_error_m).all(1)),  # (N,): all along axis 1
        frame=grasps.frame,
        T_world_camera=grasps.T_world_camera,
        object_id=grasps.object_id,
    )
