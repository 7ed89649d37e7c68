"""Clearing a planned grasp pose out of the object and the table before it runs.

The retargeting matches the MANO grasp's fingertips and phalanges; the robot hands are bulkier,
so the matched pose often puts a link 1–2 cm into the object, or into the table under it. A
simulation runs such a plan only because the contact solver pushes the object (or the hand)
aside; an arm would shove the object or drive into the table (docs/results_log.md, "Counted
strictly"). Here the pose is made one an arm could reach, kinematically (``RobotGraspSim``'s
planned-penetration checks), in two steps:

1. open the fingers toward their pre-grasp angles, q(a) = q + a · (q_open − q), by the least
   a ∈ [0, 1] (bisection) that leaves the hand at most ``max_object_m`` into the object and
   ``max_table_m`` into the table;
2. if even open fingers are too deep (the palm is), back the hand off along its approach
   (grasp → pre-grasp) by the least distance that clears it, with the fingers as retargeted
   or open, whichever needs less; if the pre-grasp is still too deep, the hand stops there and
   ``depth_m`` says by how much it misses.

The plan then approaches the cleared pose and force-closes toward the *original* grasp's
closing targets (``plan_grasp(..., q_close=...)``), so the fingers close onto the object from
outside, as a position-controlled hand does, and press where the retargeted grasp would.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from hug_grasp.execution.clearance import MAX_DEPTH_M
from hug_grasp.execution.grasp_sim import RobotGraspSim
from hug_grasp.execution.plan import Plan, PlanLimits, closing_targets, plan_grasp
from hug_grasp.io.robot_grasps import RobotGrasps
from hug_grasp.robots.config import RobotHandConfig

BISECTIONS = 12  # a 4096th of the range: < 0.1 mm of a 4 cm back-off
# hug execute clears to this depth in the observed object's estimate: the strict 10 mm less 6 mm
# for the estimate's error (cleared to 10 mm in it, most poses were 10-12 mm into the true object).
ESTIMATE_OBJECT_M = 0.004
MARGIN_M = 1e-4  # cleared this far inside the limits: the plan's own (interpolated) pose is within them


@dataclass(frozen=True)
class ClearedPose:
    T_robot: np.ndarray  # (4, 4) the grasp pose, backed off when ``backed_m`` > 0
    q: np.ndarray  # (n,) the joints, opened by ``opened`` toward the pre-grasp's
    opened: float  # a: 0 as retargeted, 1 fully open
    backed_m: float  # how far the hand moved back along its approach
    depth_m: float  # how deep the cleared pose still reaches past the limits (0: clear)


def _least(too_deep, hi: float) -> float:
    """The least x in [0, hi] with ``too_deep(x)`` false, by bisection (too_deep(hi) is false)."""
    lo = 0.0
    for _ in range(BISECTIONS):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if too_deep(mid) else (lo, mid)
    return hi


def clear_grasp(
    sim: RobotGraspSim,
    T_grasp: np.ndarray,
    T_pregrasp: np.ndarray,
    q: np.ndarray,
    q_open: np.ndarray,
    *,
    max_object_m: float,
    max_table_m: float = MAX_DEPTH_M,
) -> ClearedPose:
    """The grasp pose (``sim``'s frame) cleared out of ``sim``'s object and table (module
    docstring); unchanged when it already is clear."""

    def excess(T: np.ndarray, joints: np.ndarray) -> float:
        inside = sim.planned_object_penetration(T, joints) - (max_object_m - MARGIN_M)
        below = sim.planned_table_penetration(T, joints) - (max_table_m - MARGIN_M)
        return max(inside, below, 0.0)

    def opened(a: float) -> np.ndarray:
        return q + a * (q_open - q)

    if excess(T_grasp, q) == 0.0:
        return ClearedPose(T_grasp, q, 0.0, 0.0, 0.0)
    if excess(T_grasp, opened(1.0)) == 0.0:
        a = _least(lambda x: excess(T_grasp, opened(x)) > 0, 1.0)
        return ClearedPose(T_grasp, opened(a), a, 0.0, 0.0)
    axis = T_pregrasp[:3, 3] - T_grasp[:3, 3]
    length = float(np.linalg.norm(axis))

    def backed(s: float) -> np.ndarray:
        T = T_grasp.copy()
        T[:3, 3] += s * axis / max(length, 1e-12)
        return T

    # Backed off with the fingers as retargeted or open, whichever needs less.
    best = None
    for a in (0.0, 1.0):
        joints = opened(a)
        left_m = excess(backed(length), joints)
        s = length
        if left_m == 0.0 and length > 0.0:
            s = _least(lambda x, j=joints: excess(backed(x), j) > 0, length)
        if best is None or (left_m, s) < (best.depth_m, best.backed_m):
            best = ClearedPose(backed(s), joints, a, s, left_m)
    return best


def cleared_plan(
    sim: RobotGraspSim,
    grasps: RobotGrasps,
    k: int,
    config: RobotHandConfig,
    limits: PlanLimits,
    *,
    max_object_m: float,
) -> tuple[Plan, ClearedPose]:
    """The plan of row ``k`` of ``grasps`` (``sim``'s frame) to its cleared pose, closing toward
    the retargeted grasp's force-close targets."""
    q_open = grasps.q_pregrasp[k]
    pose = clear_grasp(
        sim, grasps.T_robot[k], grasps.T_pregrasp[k], grasps.q[k], q_open, max_object_m=max_object_m
    )
    row = replace(grasps.select(slice(k, k + 1)), T_robot=pose.T_robot[None], q=pose.q[None])
    q_close = closing_targets(grasps.q[k], q_open, config)
    return plan_grasp(row, 0, config, limits, q_close), pose
