"""The default backend: the robot hand floating in MuJoCo, as both the ``Arm`` (the mocap body
that the palm is welded to) and the ``Hand`` (the position actuators)."""

from __future__ import annotations

import mujoco
import numpy as np

from hug_grasp.robots.config import RobotHandConfig
from hug_grasp.robots.sim_hand import AttachedHand, attach_hand


class MujocoRobot:
    def __init__(self, config: RobotHandConfig, step_s: float = 0.01) -> None:
        spec = mujoco.MjSpec()
        spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[2, 2, 0.1], pos=[0, 0, -1.0])
        attach_hand(spec, config)
        spec.option.timestep = 0.002
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self.hand = AttachedHand(self.model, config)
        self.joint_names = config.joints
        self.substeps = max(1, round(step_s / self.model.opt.timestep))
        self.started = False

    def connect(self) -> None:
        mujoco.mj_forward(self.model, self.data)

    def move_to(self, T_base_tool: np.ndarray) -> None:
        if self.started:
            self.hand.drive(self.data, T_base_tool)
        else:  # start the palm where it is sent, not at the origin
            self.hand.place(self.data, T_base_tool)
            self.started = True

    def command(self, q: np.ndarray) -> None:
        """Set the joint targets and advance the simulation by one command period."""
        self.data.ctrl[self.hand.actuators] = q
        mujoco.mj_step(self.model, self.data, self.substeps)

    def read(self) -> np.ndarray:
        return self.data.qpos[self.hand.joint_qpos].copy()

    def palm_pose(self) -> np.ndarray:
        return self.hand.palm_pose(self.data)

    def stop(self) -> None:
        pass
