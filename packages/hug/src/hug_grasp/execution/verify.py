"""Does a retargeted grasp hold? Simulated on the observed object before the robot runs it.

The ranking and the retargeting look at geometry; whether a robot hand holds an object is
physics. ``hug execute`` therefore runs each candidate grasp (best-ranked first) in MuJoCo on
the object as the frame sees it (``execution/observed_object.py``: the completed convex hull
on its support), with the benchmark's protocol (``sim/grasp_sim.py``: pre-grasp, approach,
force-close, lift), and executes the first that lifts it. The object's mass and friction are
unknown from one frame: the hull is given ``density_kg_m3`` and the benchmark objects' contact
parameters (``VerifyParams``).

The grasps move from the camera frame into the simulation by

    T_sim_camera = T_rest · T_support_camera

with T_rest the estimate's pose after settling on the table (z = 0 is the support); the lift
goes along the support's normal.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import mujoco

from hug_grasp.execution.observed_object import ObservedObject
from hug_grasp.execution.plan import PlanLimits, plan_grasp
from hug_grasp.io.robot_grasps import RobotGrasps
from hug_grasp.robots.config import RobotHandConfig
from hug_grasp.sim.grasp_sim import Protocol, RobotGraspSim, SimOutcome


@dataclass(frozen=True)
class VerifyParams:
    density_kg_m3: float = 500.0  # the benchmark objects' median is about 500
    # The contact of aria2mesh's collision geoms (its assets' MJCF defaults).
    friction: tuple[float, float, float] = (0.9, 0.01, 0.0001)
    solref: tuple[float, float] = (0.004, 1.0)
    solimp: tuple[float, float, float] = (0.95, 0.99, 0.001)
    margin_m: float = 0.0005


def object_spec(observed: ObservedObject, p: VerifyParams = VerifyParams()) -> mujoco.MjSpec:
    """A MuJoCo spec of the estimate alone: one free body, its hull a mesh geom, the solver
    options of the benchmark's object MJCF."""
    spec = mujoco.MjSpec()
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 10
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.add_mesh(name="observed", uservert=observed.vertices_support.ravel().tolist())
    body = spec.worldbody.add_body(name="observed")
    body.add_freejoint()
    body.add_geom(
        type=mujoco.mjtGeom.mjGEOM_MESH,
        meshname="observed",
        density=p.density_kg_m3,
        condim=4,
        friction=list(p.friction),
        solref=list(p.solref),
        solimp=[*p.solimp, 0.5, 2.0],
        margin=p.margin_m,
    )
    return spec


class GraspVerifier:
    """``verifier(row)``: does row ``row`` of camera-frame ``grasps`` lift the observed object in
    simulation? Each row is simulated once; ``outcomes`` keeps what was simulated."""

    def __init__(
        self,
        grasps: RobotGrasps,
        observed: ObservedObject,
        config: RobotHandConfig,
        protocol: Protocol | None = None,
        params: VerifyParams = VerifyParams(),
    ) -> None:
        self.sim = RobotGraspSim(object_spec(observed, params), config, protocol)
        protocol = self.sim.protocol
        T = self.sim.object_rest_pose @ observed.T_support_camera
        self.grasps = replace(
            grasps,
            T_robot=T @ grasps.T_robot,
            T_pregrasp=T @ grasps.T_pregrasp,
            frame="world",  # the simulation's: z up from the support, the lift along it
            T_world_camera=None,
        )
        self.config, self.limits = config, PlanLimits(lift_m=protocol.lift_m)
        self.outcomes: dict[int, SimOutcome] = {}

    def __call__(self, row: int) -> bool:
        if row not in self.outcomes:
            self.outcomes[row] = self.sim.run(plan_grasp(self.grasps, row, self.config, self.limits))
        return self.outcomes[row].success
