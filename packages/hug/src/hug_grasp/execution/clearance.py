"""Is a retargeted grasp clear of the surface the object stands on?

The retargeting matches the MANO grasp and knows nothing of the table. A robot hand is bulkier
than MANO's, so a grasp low on an object can put its fingers or palm centimetres into the
table: a simulation executes such a plan only because the table pushes the hand back, a real
arm would drive into it. Here the hand alone (its MJCF in an empty MuJoCo scene) is placed
kinematically at each grasp pose, and its colliding geoms are measured against the support
plane n·x = d (normal toward the free side; ``perception/support.py`` estimates it from the
observed points):

    depth_m[k] = max(0, d − min over the hand's geoms at (T_robot[k], q[k]) of n·x)

``hug execute`` prefers the best-ranked grasp that is reachable and at most ``MAX_DEPTH_M``
deep (``session.choose_grasp``).
"""

from __future__ import annotations

import mujoco
import numpy as np

from hug_grasp.io.robot_grasps import RobotGrasps
from hug_grasp.robots.config import RobotHandConfig
from hug_grasp.robots.sim_hand import AttachedHand, attach_hand

MAX_DEPTH_M = 0.005  # a grasp pose this far through the support is not executed unless forced


class SupportClearance:
    """The robot hand of ``config``, alone, to measure grasp poses against a plane."""

    def __init__(self, config: RobotHandConfig) -> None:
        spec = mujoco.MjSpec()
        attach_hand(spec, config)
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self.hand = AttachedHand(self.model, config)

    def depths_m(self, grasps: RobotGrasps, normal: np.ndarray, offset: float) -> np.ndarray:
        """(N,) how deep each grasp pose puts the hand through the plane normal·x = offset
        (the grasps' frame), 0 where it is clear."""
        normal = np.asarray(normal, np.float64) / np.linalg.norm(normal)
        return np.array(
            [
                self.hand.depth_below(self.data, grasps.T_robot[k], grasps.q[k], normal, float(offset))
                for k in range(len(grasps))
            ]
        )
