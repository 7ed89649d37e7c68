"""Grasps measured against the support surface: the plane estimated from a frame's depth is the
scene's table, and the hand-alone clearance agrees with the benchmark simulation's table check
in any frame."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from hug_grasp.execution.clearance import SupportClearance
from hug_grasp.execution.grasp_sim import RobotGraspSim
from hug_grasp.io.rgbd_frame import read_rgbd_frame
from hug_grasp.io.robot_grasps import RobotGrasps
from hug_grasp.robots.config import load_robot_hand

FRAME = Path(__file__).resolve().parents[3] / "examples" / "frame.npz"
BOX = """<mujoco><worldbody><body name="box" pos="0 0 0.03"><freejoint/>
<geom type="box" size="0.03 0.03 0.03" mass="0.1"/></body></worldbody></mujoco>
"""


def test_the_support_estimated_from_the_shipped_frame_is_its_table() -> None:
    """The shipped frame is a benchmark view: its table top is the world's z = 0 (its floor,
    0.75 m lower, fills more of the frame). The support that ``hug predict`` estimates under the
    README's click, in the camera frame, is that table top seen through T_world_camera."""
    from hug_grasp.prediction.frame import predict_frame
    from hug_grasp.prediction.loading import load_predictor

    frame = read_rgbd_frame(FRAME)
    prediction = predict_frame(
        load_predictor(None, None, "cpu", "auto", "numpy"), frame, (112, 98), samples=1
    )
    normal, offset = prediction.support
    R, t = frame.T_world_camera[:3, :3], frame.T_world_camera[:3, 3]
    up_camera = R.T @ [0.0, 0.0, 1.0]  # the world's up, camera frame
    table_offset = up_camera @ (R.T @ -t)  # the world's origin, on the table top
    assert np.degrees(np.arccos(np.clip(normal @ up_camera, -1, 1))) < 2.0
    assert offset == pytest.approx(table_offset, abs=0.005)


def _grasps(config, T: np.ndarray, q: np.ndarray) -> RobotGrasps:
    n = len(T)
    return RobotGrasps(
        config.name, config.joints, q, np.repeat(config.open[None], n, 0), T, T,
        np.zeros((n, 5)), np.ones(n, bool), "camera",
    )  # fmt: skip


@pytest.mark.parametrize("name", ["ability", "wuji"])
def test_clearance_is_the_simulations_table_depth_in_any_frame(tmp_path: Path, name: str) -> None:
    """The hand alone against the plane z = 0 measures what the benchmark simulation measures
    against its table top, pose for pose; moved with its plane into another frame (a camera
    looking down at the table), every depth is unchanged."""
    (tmp_path / "object.xml").write_text(BOX)
    config = load_robot_hand(name)
    sim = RobotGraspSim(tmp_path / "object.xml", config, None)
    rng = np.random.default_rng(0)
    T = np.repeat(np.eye(4)[None], 6, 0)
    T[:, :3, :3] = Rotation.random(6, random_state=1).as_matrix()
    T[:, :3, 3] = np.c_[rng.uniform(0.2, 0.4, 6), rng.uniform(-0.1, 0.1, 6), rng.uniform(-0.03, 0.15, 6)]
    q = config.lower + rng.uniform(0, 1, (6, len(config.joints))) * (config.upper - config.lower)
    expected = np.array([sim.planned_table_penetration(T[k], q[k]) for k in range(6)])
    # deep and clear poses both
    assert (expected > 0.005).sum() >= 2
    assert (expected == 0).sum() >= 1
    clearance = SupportClearance(config)
    up = np.array([0.0, 0.0, 1.0])
    assert clearance.depths_m(_grasps(config, T, q), up, 0.0) == pytest.approx(expected, abs=1e-9)
    G = np.eye(4)  # the world seen from a camera 0.6 m away, looking down at 45 degrees
    G[:3, :3] = Rotation.from_euler("xz", [135, 20], degrees=True).as_matrix()
    G[:3, 3] = [0.1, -0.2, 0.6]
    normal = G[:3, :3] @ up
    offset = float(normal @ G[:3, 3])  # the plane through the moved origin
    moved = clearance.depths_m(_grasps(config, G @ T, q), normal, offset)
    assert moved == pytest.approx(expected, abs=1e-9)
