"""The default backend: the robot hand floating in MuJoCo, as both the ``Arm`` (the mocap body
that the palm is welded to) and the ``Hand`` (the position actuators)."""

from __future__ import annotations

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from hug.robots.config import RobotHandConfig

PREFIX = "hand/"


class MujocoRobot:
    def __init__(self, config: RobotHandConfig, step_s: float = 0.01) -> None:
        if config.mjcf is None:
            raise ValueError(f"{config.path}: description.mjcf is needed for the MuJoCo backend")
        spec = mujoco.MjSpec()
        spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[2, 2, 0.1], pos=[0, 0, -1.0])
        spec.attach(
            mujoco.MjSpec.from_file(str(config.mjcf)), frame=spec.worldbody.add_frame(), prefix=PREFIX
        )
        spec.option.timestep = 0.002
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.joint_names = config.joints
        self.actuators = [
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, PREFIX + j) for j in config.joints
        ]
        self.qpos = [m.jnt_qposadr[m.actuator_trnid[a, 0]] for a in self.actuators]
        target = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, PREFIX + "target")
        self.palm = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, PREFIX + config.palm_link)
        self.mocap = m.body_mocapid[target]
        self.substeps = max(1, round(step_s / m.opt.timestep))
        self.started = False

    def connect(self) -> None:
        mujoco.mj_forward(self.model, self.data)

    def move_to(self, T_base_tool: np.ndarray) -> None:
        w, x, y, z = np.roll(Rotation.from_matrix(T_base_tool[:3, :3]).as_quat(), 1)
        self.data.mocap_pos[self.mocap] = T_base_tool[:3, 3]
        self.data.mocap_quat[self.mocap] = [w, x, y, z]
        if not self.started:  # start the palm where it is sent, not at the origin
            adr = self.model.jnt_qposadr[self.model.body_jntadr[self.palm]]
            self.data.qpos[adr : adr + 3] = T_base_tool[:3, 3]
            self.data.qpos[adr + 3 : adr + 7] = [w, x, y, z]
            self.started = True

    def command(self, q: np.ndarray) -> None:
        """Set the joint targets and advance the simulation by one command period."""
        self.data.ctrl[self.actuators] = q
        mujoco.mj_step(self.model, self.data, self.substeps)

    def read(self) -> np.ndarray:
        return self.data.qpos[self.qpos].copy()

    def palm_pose(self) -> np.ndarray:
        T = np.eye(4)
        T[:3, :3] = self.data.xmat[self.palm].reshape(3, 3)
        T[:3, 3] = self.data.xpos[self.palm]
        return T

    def stop(self) -> None:
        pass
