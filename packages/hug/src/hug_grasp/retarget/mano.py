"""From MANO grasps to robot targets and poses (conventions.md §7, formats.md §11).

For a grasp with wrist rotation W and wrist position p in frame F, the MANO palm sits at
``T_F_palm = [W · palm_axes | W · (palm_origin − J0) + p]``; the robot hand frame at
``T_F_robot = T_F_palm · T_palm_robot`` (the config's fixed per-hand offset; with the "vector"
method the palm frame is anchored at the wrist joint instead) and the pre-grasp at
``T_F_pre = T_F_robot · [I | pregrasp_offset]``. Retargeting targets are the grasp's landmarks
expressed in the robot hand frame.
"""

from __future__ import annotations

import numpy as np

from hug_grasp.io.canonical_hand import CanonicalHand
from hug_grasp.io.grasps import Grasps
from hug_grasp.robots.config import RobotHandConfig


def palm_poses(grasps: Grasps, hand: CanonicalHand) -> np.ndarray:
    """(N, 4, 4) MANO palm frames of the grasps, in the grasps' frame."""
    W = grasps.wrist_rotation
    T = np.tile(np.eye(4), (len(grasps), 1, 1))
    T[:, :3, :3] = W @ np.asarray(hand["palm_axes"], np.float64)
    offset = np.asarray(hand["palm_origin"], np.float64) - np.asarray(hand["rest_joints"], np.float64)[0]
    T[:, :3, 3] = W @ offset + grasps.wrist_position
    return T


def robot_poses(
    grasps: Grasps, hand: CanonicalHand, config: RobotHandConfig
) -> tuple[np.ndarray, np.ndarray]:
    """(N, 4, 4) robot hand poses at the grasp and at the pre-grasp, in the grasps' frame.

    ``retarget.method`` "position" anchors the offset at the palm origin (conventions.md §7);
    "vector" (the shipped hands) at the wrist joint, with the palm frame's axes: the robot hand
    frame's origin sits at the robot's wrist, so wrist-to-joint vectors of the human hand map
    onto the robot's own, whatever the palm's length."""
    palm = palm_poses(grasps, hand)
    if config.retarget.get("method", "position") == "vector":
        palm[:, :3, 3] = grasps.wrist_position
    T_robot = palm @ config.T_palm_robot
    return T_robot, pregrasp_poses(T_robot, config)


def pregrasp_poses(T_robot: np.ndarray, config: RobotHandConfig) -> np.ndarray:
    """(N, 4, 4) pre-grasp poses: the robot hand poses moved by ``pregrasp_offset`` in their frame."""
    offset = np.eye(4)
    offset[:3, 3] = config.pregrasp_offset
    return T_robot @ offset


def robot_targets(grasps: Grasps, T_robot: np.ndarray, config: RobotHandConfig) -> np.ndarray:
    """(N, L, 3) targets of the config's correspondences in each grasp's robot hand frame."""
    landmarks = grasps.landmarks[:, [c.landmark for c in config.correspondences]]
    R, t = T_robot[:, :3, :3], T_robot[:, :3, 3]
    return np.einsum("nji,nlj->nli", R, landmarks - t[:, None])
