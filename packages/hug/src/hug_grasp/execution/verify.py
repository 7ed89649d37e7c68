"""Does a retargeted grasp hold? Simulated on the observed object before the robot runs it.

The ranking and the retargeting look at geometry; whether a robot hand holds an object is
physics. ``hug execute`` therefore runs each candidate grasp (best-ranked first) in MuJoCo on
the object as the frame sees it (``perception/observed_object.py``: the completed convex hull
on its support), with the benchmark's protocol (``execution/grasp_sim.py``: pre-grasp, approach,
force-close, lift), and executes the first that lifts it. With ``clear_object_m`` (``hug
execute``'s default, ``--clear``) each candidate's pose is first cleared out of the estimate
(``execution/clear.py``), and that cleared grasp is what is simulated and run. The object's
mass and friction are unknown from one frame: the hull is given ``ObservedContact``'s density
and the benchmark objects' contact, in the same ``object.xml`` and ``visual.obj`` that ``hug
bench --verify`` writes (``io/observed_bench.py``). With ``search`` = N (``hug execute
--search``), a candidate that does not lift the estimate can be searched
(:meth:`GraspVerifier.search`): its moves 1 … N − 1 of ``execution/moves.py`` (move 0 is the
grasp as it is) tried on the estimate in turn, the first that lifts it kept.

The grasps move from the camera frame into the simulation by

    T_sim_camera = T_rest · T_support_camera

with T_rest the estimate's pose after settling on the table (z = 0 is the support); the lift
goes along the support's normal.
"""

from __future__ import annotations

from dataclasses import replace
from typing import cast

import mujoco
import numpy as np

from hug_grasp.execution.clear import ClearedPose, cleared_plan
from hug_grasp.execution.grasp_sim import RobotGraspSim, SimOutcome, SimProtocol
from hug_grasp.execution.moves import MOVES
from hug_grasp.execution.plan import PlanLimits, plan_grasp
from hug_grasp.execution.search import search_grasp
from hug_grasp.io.observed_bench import ObservedContact, object_files
from hug_grasp.io.robot_grasps import RobotGrasps
from hug_grasp.perception.observed_object import ObservedObject
from hug_grasp.robots.config import RobotHandConfig


def object_spec(observed: ObservedObject, contact: ObservedContact | None = None) -> mujoco.MjSpec:
    """The estimate's MJCF (``io/observed_bench.object_files``) as a spec, built in memory."""
    files = object_files("observed", observed.vertices_support, observed.faces, contact)
    return mujoco.MjSpec.from_string(files["object.xml"].decode(), assets={"visual.obj": files["visual.obj"]})


class GraspVerifier:
    """``verifier(row)``: does row ``row`` of camera-frame ``grasps`` lift the observed object in
    simulation? Each row is simulated once; ``outcomes`` keeps what was simulated. With
    ``clear_object_m``, each pose is first cleared to that depth in the estimate and 5 mm in
    its support (``execution/clear.py``), ``poses`` keeps the cleared poses and
    :meth:`executed` gives the camera-frame grasp to run. ``search(row)`` tries a row's moves
    (module docstring); ``moved`` keeps the rows a move made lift the estimate, and
    :meth:`search_move` says which."""

    def __init__(
        self,
        grasps: RobotGrasps,
        observed: ObservedObject,
        config: RobotHandConfig,
        *,
        protocol: SimProtocol | None = None,
        contact: ObservedContact | None = None,
        clear_object_m: float | None = None,
        search: int = 0,
    ) -> None:
        self.sim = RobotGraspSim(object_spec(observed, contact), config, protocol)
        self.T_sim_camera = T = self.sim.object_rest_pose @ observed.T_support_camera
        self.camera_grasps, self.clear_object_m = grasps, clear_object_m
        self.grasps = replace(
            grasps,
            T_robot=T @ grasps.T_robot,
            T_pregrasp=T @ grasps.T_pregrasp,
            frame="world",  # the simulation's: z up from the support, the lift along it
            T_world_camera=None,
        )
        self.config, self.limits = config, PlanLimits(lift_m=self.sim.protocol.lift_m)
        self.outcomes: dict[int, SimOutcome] = {}
        self.poses: dict[int, ClearedPose] = {}
        self.moves = MOVES[1:search]  # move 0, the grasp as it is, is what __call__ tries
        self.moved, self.searched = {}, set()

    def __call__(self, row: int) -> bool:
        if row not in self.outcomes:
            if self.clear_object_m is None:
                plan = plan_grasp(self.grasps, row, self.config, self.limits)
            else:
                plan, self.poses[row] = cleared_plan(
                    self.sim, self.grasps, row, self.config, self.limits, max_object_m=self.clear_object_m
                )
            self.outcomes[row] = self.sim.run(plan)
        return self.outcomes[row].success

    def search(self, row: int) -> bool:
        """Does one of ``moves`` of row ``row`` (``__call__`` tried it as it is) lift the
        estimate? The first that does replaces the row's outcome and pose."""
        if row not in self.searched and self.moves:
            self.searched.add(row)
            found = search_grasp(
                self.sim,
                self.grasps,
                row,
                self.config,
                self.limits,
                clear_object_m=self.clear_object_m,
                moves=self.moves,
            )
            if found.move >= 0:
                self.outcomes[row], self.moved[row] = found.outcome, found
                if found.pose is not None:
                    self.poses[row] = found.pose
        return row in self.moved

    def search_move(self, row: int) -> int | None:
        """The index in ``MOVES`` of the move that made row ``row`` lift the estimate (None:
        not moved)."""
        found = self.moved.get(row)
        return None if found is None else found.move + 1  # self.moves starts at MOVES[1]

    def executed(self, row: int) -> RobotGrasps:
        """The camera-frame grasps with row ``row`` as it was simulated: moved when a move made
        it lift the estimate, its cleared pose when it was cleared (plan it with the row's
        original ``closing_targets``)."""
        found, pose = self.moved.get(row), self.poses.get(row)
        if found is None and pose is None:
            return self.camera_grasps
        g, T_camera_sim = self.camera_grasps, np.linalg.inv(self.T_sim_camera)
        T_robot, T_pregrasp, q = g.T_robot.copy(), g.T_pregrasp.copy(), g.q.copy()
        if found is not None:
            T_robot[row], q[row] = T_camera_sim @ found.planned.T_robot[0], found.planned.q[0]
            T_pregrasp[row] = T_camera_sim @ found.moved.T_pregrasp[0]
        else:  # not both None
            pose = cast(ClearedPose, pose)
            T_robot[row], q[row] = T_camera_sim @ pose.T_robot, pose.q
        return replace(g, T_robot=T_robot, T_pregrasp=T_pregrasp, q=q)
