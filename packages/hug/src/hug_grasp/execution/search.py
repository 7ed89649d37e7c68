"""The robot hand's own oracle: a search around one retargeted grasp, verified in simulation.

The MANO oracle grasps are physics-verified: sampled on the object and kept only when the MANO
hand lifts it (aria2mesh's ``bench/oracle.py``). Retargeted to a robot hand they are no longer
verified: the robot's links are bulkier and its fingers fewer, and about half of them drop the
object (docs/results_log.md, "Robot hands on the same grasps"). Where the object's mesh is known (a
benchmark), the robot hand can be given the same standard: try small rigid moves of the
retargeted grasp, each run by the protocol on the object, and keep the first that lifts it.

The moves are ``execution/moves.py``'s ``MOVES``, tried in order: rigid moves of the whole
grasp about its fingertips (deeper, shallower, turned about its approach, tilted). With
``clear_object_m`` each moved pose is first cleared out of the object and the table
(``execution/clear.py``), and a move that cannot be cleared (the hand still too deep at its
pre-grasp) is not kept, nor simulated: what is kept is a plan an arm could run. The first move
is the identity: a grasp that holds as retargeted (and cleared) is kept as it is, and a grasp
none of whose moves holds is reported by the identity's outcome.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import cast

import numpy as np

from hug_grasp.execution.clear import ClearedPose, cleared_plan
from hug_grasp.execution.grasp_sim import RobotGraspSim, SimOutcome
from hug_grasp.execution.moves import MOVES, Move, move_transform
from hug_grasp.execution.plan import PlanLimits, plan_grasp
from hug_grasp.io.robot_grasps import RobotGrasps
from hug_grasp.robots.config import RobotHandConfig


@dataclass
class SearchResult:
    outcome: SimOutcome  # of the kept move (the first that held, else the identity)
    move: int  # its index in the moves; -1 when none held
    tried: int  # how many moves were tried: simulated, or passed over as not clearable
    pose: ClearedPose | None  # the kept move's cleared pose (with ``clear_object_m``)
    moved: RobotGrasps  # the kept move's grasp, one row, before it was cleared

    @property
    def planned(self) -> RobotGrasps:
        """The kept grasp as it ran: moved, and cleared when it was (plan it with the closing
        targets of the grasp before it was cleared, as ``cleared_plan`` does)."""
        if self.pose is None:
            return self.moved
        return replace(self.moved, T_robot=self.pose.T_robot[None], q=self.pose.q[None])


def search_grasp(
    sim: RobotGraspSim,
    grasps: RobotGrasps,
    k: int,
    config: RobotHandConfig,
    limits: PlanLimits,
    *,
    clear_object_m: float | None = None,
    moves: tuple[Move, ...] = MOVES,
) -> SearchResult:
    """Row ``k`` of ``grasps`` (``sim``'s frame) moved by each of ``moves`` in turn until one
    lifts the object, cleared to ``clear_object_m`` when given (module docstring)."""
    if not moves:
        raise ValueError("search_grasp: no moves to try")
    T_grasp, T_pre = grasps.T_robot[k], grasps.T_pregrasp[k]
    centre = sim.planned_tip_positions(T_grasp, grasps.q[k]).mean(axis=0)
    approach = T_pre[:3, 3] - T_grasp[:3, 3]
    if np.linalg.norm(approach) < 1e-9:
        approach = -T_grasp[:3, 2]  # no approach: the palm's -z, out of the hand
    first = None
    for index, move in enumerate(moves):
        D = move_transform(move, centre, approach, T_grasp[:3, 0])
        row = replace(
            grasps.select(slice(k, k + 1)), T_robot=(D @ T_grasp)[None], T_pregrasp=(D @ T_pre)[None]
        )
        if clear_object_m is None:
            plan, pose = plan_grasp(row, 0, config, limits), None
        else:
            plan, pose = cleared_plan(sim, row, 0, config, limits, max_object_m=clear_object_m)
        unclear = pose is not None and pose.depth_m > 0  # no plan an arm could run: not kept
        if unclear and first is not None:
            continue  # nor simulated (the identity is, to be reported)
        outcome = sim.run(plan)
        if outcome.success and not unclear:
            return SearchResult(outcome, index, index + 1, pose, row)
        first = first or SearchResult(outcome, -1, 0, pose, row)
    return replace(cast(SearchResult, first), tried=len(moves))  # set by the first move
