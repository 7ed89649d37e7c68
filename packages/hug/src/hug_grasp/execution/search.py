"""The robot hand's own oracle: a search around one retargeted grasp, verified in simulation.

The MANO oracle grasps are physics-verified: sampled on the object and kept only when the MANO
hand lifts it (aria2mesh's ``bench/oracle.py``). Retargeted to a robot hand they are no longer
verified: the robot's links are bulkier and its fingers fewer, and about half of them drop the
object (docs/results.md, "Robot hands on the same grasps"). Where the object's mesh is known (a
benchmark), the robot hand can be given the same standard: try small rigid moves of the
retargeted grasp, each run by the protocol on the object, and keep the first that lifts it.

The moves are ``MOVES``, tried in order, each a rigid transform Δ of the whole grasp (grasp
and pre-grasp poses alike, so the approach keeps its direction relative to the hand) about the
grasp's centre c (the mean of the robot's fingertips at the grasp pose), in the frame of the
approach (a: the unit vector from the grasp to the pre-grasp position; u, v: two unit vectors
perpendicular to it, u along the palm frame's x projected off a):

    Δ = Trans(c + along · a) · Rot(a, spin) · Rot(u, tilt_u) · Rot(v, tilt_v) · Trans(−c)

so ``along`` < 0 moves the hand further into the grasp, ``spin`` turns it about its approach,
and the tilts change the approach's direction around c. With ``clear_object_m`` each moved pose
is first cleared out of the object and the table (``execution/clear.py``), so what is kept is
a plan an arm could run. The first move is the identity: a grasp that holds as retargeted is
kept as it is, and a grasp none of whose moves holds is reported by the identity's outcome.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial.transform import Rotation

from hug_grasp.execution.clear import ClearedPose, cleared_plan
from hug_grasp.execution.grasp_sim import RobotGraspSim, SimOutcome
from hug_grasp.execution.plan import PlanLimits, plan_grasp
from hug_grasp.io.robot_grasps import RobotGrasps
from hug_grasp.robots.config import RobotHandConfig


@dataclass(frozen=True)
class Move:
    along_m: float = 0.0  # along the approach: < 0 further into the grasp
    spin_deg: float = 0.0  # about the approach
    tilt_u_deg: float = 0.0  # about u (the palm's x, perpendicular to the approach)
    tilt_v_deg: float = 0.0  # about v = a × u


# In the order tried: the grasp as retargeted, deeper and shallower, turned, then tilted.
MOVES = (
    Move(),
    Move(along_m=-0.01),
    Move(along_m=0.01),
    Move(spin_deg=15.0),
    Move(spin_deg=-15.0),
    Move(tilt_u_deg=15.0),
    Move(tilt_u_deg=-15.0),
    Move(tilt_v_deg=15.0),
    Move(tilt_v_deg=-15.0),
    Move(along_m=-0.02),
    Move(spin_deg=30.0),
    Move(spin_deg=-30.0),
    Move(along_m=-0.01, spin_deg=15.0),
    Move(along_m=-0.01, spin_deg=-15.0),
    Move(tilt_u_deg=30.0),
    Move(tilt_u_deg=-30.0),
)


def move_transform(move: Move, centre: np.ndarray, approach: np.ndarray, palm_x: np.ndarray) -> np.ndarray:
    """Δ of the module docstring (4 x 4, the grasps' frame)."""
    a = approach / np.linalg.norm(approach)
    u = palm_x - (palm_x @ a) * a
    if np.linalg.norm(u) < 1e-6:  # the palm's x along the approach: any perpendicular will do
        u = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(a, u)
    R = (
        Rotation.from_rotvec(np.deg2rad(move.spin_deg) * a)
        * Rotation.from_rotvec(np.deg2rad(move.tilt_u_deg) * u)
        * Rotation.from_rotvec(np.deg2rad(move.tilt_v_deg) * v)
    ).as_matrix()
    D = np.eye(4)
    D[:3, :3] = R
    D[:3, 3] = centre + move.along_m * a - R @ centre
    return D


@dataclass
class SearchResult:
    outcome: SimOutcome  # of the kept move (the first that held, else the identity)
    move: int  # its index in the moves; -1 when none held
    tried: int  # how many moves were simulated
    pose: ClearedPose | None  # the kept move's cleared pose (with ``clear_object_m``)


def search_grasp(
    sim: RobotGraspSim,
    grasps: RobotGrasps,
    k: int,
    config: RobotHandConfig,
    limits: PlanLimits,
    clear_object_m: float | None = None,
    moves: tuple[Move, ...] = MOVES,
) -> SearchResult:
    """Row ``k`` of ``grasps`` (``sim``'s frame) moved by each of ``moves`` in turn until one
    lifts the object (module docstring)."""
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
            plan, pose = cleared_plan(sim, row, 0, config, limits, clear_object_m)
        outcome = sim.run(plan)
        if outcome.success:
            return SearchResult(outcome, index, index + 1, pose)
        first = first or SearchResult(outcome, -1, 0, pose)
    return replace(first, tried=len(moves))
