"""A robot hand's MJCF inside a MuJoCo scene: attaching it, and posing and commanding it.

The MJCF follows formats.md §11: the palm body (the config's ``palm_link``) is a free body
welded to the mocap body ``target``, with one position actuator per actuated joint, named like
it. Both the benchmark simulation (``hug sim``) and the MuJoCo driver use this one piece.
"""

from __future__ import annotations

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from hug_grasp.robots.config import RobotHandConfig

PREFIX = "hand/"  # names of the attached hand's elements


def attach_hand(spec: mujoco.MjSpec, config: RobotHandConfig) -> None:
    """Add the hand of ``config`` to ``spec`` (before compiling)."""
    if config.mjcf is None:
        raise ValueError(f"{config.path}: description.mjcf is needed for simulation")
    spec.attach(mujoco.MjSpec.from_file(str(config.mjcf)), frame=spec.worldbody.add_frame(), prefix=PREFIX)


def lowest_along(model: mujoco.MjModel, data: mujoco.MjData, geom: int, up: np.ndarray) -> float:
    """min over the geom's points p of up·p (``up`` a unit vector, world frame): spheres,
    capsules, cylinders and boxes exactly, any other shape by its bounding sphere."""
    c, R, size = data.geom_xpos[geom], data.geom_xmat[geom].reshape(3, 3), model.geom_size[geom]
    kind, centre = model.geom_type[geom], float(up @ c)
    if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
        return centre - size[0]
    axis = abs(float(up @ R[:, 2]))  # |cos| of the angle between up and the geom's z axis
    if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
        return centre - axis * size[1] - size[0]
    if kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
        return centre - axis * size[1] - np.sqrt(max(0.0, 1 - axis**2)) * size[0]
    if kind == mujoco.mjtGeom.mjGEOM_BOX:
        return centre - float(np.abs(up @ R) @ size)
    return centre - float(model.geom_rbound[geom])


def pose(model: mujoco.MjModel, data: mujoco.MjData, body: int) -> np.ndarray:
    """4 x 4 world pose of ``body``."""
    T = np.eye(4)
    T[:3, :3] = data.xmat[body].reshape(3, 3)
    T[:3, 3] = data.xpos[body]
    return T


class AttachedHand:
    """Ids of an attached hand in a compiled model, and how to move it."""

    def __init__(self, model: mujoco.MjModel, config: RobotHandConfig) -> None:
        def body(name: str) -> int:
            return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, PREFIX + name)

        self.model, self.config = model, config
        self.palm = body(config.palm_link)
        self.mocap = model.body_mocapid[body("target")]
        self.actuators = [
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, PREFIX + j) for j in config.joints
        ]
        if min(self.actuators) < 0:
            raise ValueError(f"{config.mjcf}: expected position actuators named {', '.join(config.joints)}")
        self.joint_qpos = [model.jnt_qposadr[model.actuator_trnid[a, 0]] for a in self.actuators]
        # Joints that follow an actuated one (qpos address, source column, multiplier, offset).
        self.coupled_qpos = []
        for c in config.coupled:
            j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, PREFIX + c.name)
            if j >= 0:
                self.coupled_qpos.append(
                    (model.jnt_qposadr[j], config.joints.index(c.source), c.multiplier, c.offset)
                )
        self.free_qpos = model.jnt_qposadr[model.body_jntadr[self.palm]]
        self.tip_geoms = [
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, PREFIX + link)
            for link in config.tip_links.values()
        ]
        self.geoms = {g for g in range(model.ngeom) if self._below_palm(model.geom_bodyid[g])}
        # The geoms that collide (not visual-only): what can touch a table.
        self.colliding = [g for g in sorted(self.geoms) if model.geom_contype[g] or model.geom_conaffinity[g]]

    def _below_palm(self, body: int) -> bool:
        while body > 0:
            if body == self.palm:
                return True
            body = self.model.body_parentid[body]
        return False

    def drive(self, data: mujoco.MjData, T: np.ndarray, q: np.ndarray | None = None) -> None:
        """Move the wrist target to pose ``T`` (world frame) and set the joint targets ``q``."""
        w, x, y, z = np.roll(Rotation.from_matrix(T[:3, :3]).as_quat(), 1)
        data.mocap_pos[self.mocap], data.mocap_quat[self.mocap] = T[:3, 3], [w, x, y, z]
        if q is not None:
            data.ctrl[self.actuators] = q

    def place(self, data: mujoco.MjData, T: np.ndarray, q: np.ndarray | None = None) -> None:
        """``drive``, with the palm put at ``T`` at once (at rest), not pulled there by the weld."""
        self.drive(data, T, q)
        adr = self.free_qpos
        data.qpos[adr : adr + 3] = T[:3, 3]
        data.qpos[adr + 3 : adr + 7] = data.mocap_quat[self.mocap]
        data.qvel[self.model.body_dofadr[self.palm] : self.model.body_dofadr[self.palm] + 6] = 0

    def set_joints(self, data: mujoco.MjData, q: np.ndarray) -> None:
        """Put the joints at ``q`` (actuated order) at once, the coupled ones with them."""
        data.qpos[self.joint_qpos] = q
        for adr, source, multiplier, offset in self.coupled_qpos:
            data.qpos[adr] = multiplier * q[source] + offset

    def palm_pose(self, data: mujoco.MjData) -> np.ndarray:
        return pose(self.model, data, self.palm)

    def depth_below(
        self, data: mujoco.MjData, T: np.ndarray, q: np.ndarray, normal: np.ndarray, offset: float
    ) -> float:
        """How far (m, 0 when clear) the hand at pose ``T`` (world frame) with joints ``q``, placed
        kinematically, reaches through the plane normal·p = offset from its ``normal`` side. The
        hand is left placed there; the caller restores its scene."""
        self.place(data, T, q)
        self.set_joints(data, q)
        mujoco.mj_kinematics(self.model, data)
        lowest = min(lowest_along(self.model, data, g, normal) for g in self.colliding)
        return max(offset - lowest, 0.0)
