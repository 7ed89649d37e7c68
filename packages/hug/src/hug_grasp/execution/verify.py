"""Does a retargeted grasp hold? Simulated on the observed object before the robot runs it.

The ranking and the retargeting look at geometry; whether a robot hand holds an object is
physics. ``hug execute`` therefore runs each candidate grasp (best-ranked first) in MuJoCo on
the object as the frame sees it (``inference/observed_object.py``: the completed convex hull
on its support), with the benchmark's protocol (``execution/grasp_sim.py``: pre-grasp, approach,
force-close, lift), and executes the first that lifts it. The object's mass and friction are
unknown from one frame: the hull is given ``ObservedContact``'s density and the benchmark
objects' contact, in the same ``object.xml`` and ``visual.obj`` that ``hug bench --verify``
writes (``io/observed_bench.py``).

The grasps move from the camera frame into the simulation by

    T_sim_camera = T_rest · T_support_camera

with T_rest the estimate's pose after settling on the table (z = 0 is the support); the lift
goes along the support's normal.
"""

from __future__ import annotations

from dataclasses import replace

import mujoco

from hug_grasp.execution.grasp_sim import Protocol, RobotGraspSim, SimOutcome
from hug_grasp.execution.plan import PlanLimits, plan_grasp
from hug_grasp.inference.observed_object import ObservedObject
from hug_grasp.io.observed_bench import ObservedContact, object_files
from hug_grasp.io.robot_grasps import RobotGrasps
from hug_grasp.robots.config import RobotHandConfig


def object_spec(observed: ObservedObject, contact: ObservedContact | None = None) -> mujoco.MjSpec:
    """The estimate's MJCF (``io/observed_bench.object_files``) as a spec, built in memory."""
    files = object_files("observed", observed.vertices_support, observed.faces, contact)
    return mujoco.MjSpec.from_string(files["object.xml"].decode(), assets={"visual.obj": files["visual.obj"]})


class GraspVerifier:
    """``verifier(row)``: does row ``row`` of camera-frame ``grasps`` lift the observed object in
    simulation? Each row is simulated once; ``outcomes`` keeps what was simulated."""

    def __init__(
        self,
        grasps: RobotGrasps,
        observed: ObservedObject,
        config: RobotHandConfig,
        protocol: Protocol | None = None,
        contact: ObservedContact | None = None,
    ) -> None:
        self.sim = RobotGraspSim(object_spec(observed, contact), config, protocol)
        T = self.sim.object_rest_pose @ observed.T_support_camera
        self.grasps = replace(
            grasps,
            T_robot=T @ grasps.T_robot,
            T_pregrasp=T @ grasps.T_pregrasp,
            frame="world",  # the simulation's: z up from the support, the lift along it
            T_world_camera=None,
        )
        self.config, self.limits = config, PlanLimits(lift_m=self.sim.protocol.lift_m)
        self.outcomes: dict[int, SimOutcome] = {}

    def __call__(self, row: int) -> bool:
        if row not in self.outcomes:
            self.outcomes[row] = self.sim.run(plan_grasp(self.grasps, row, self.config, self.limits))
        return self.outcomes[row].success
