"""execution/search.py: the moves of a grasp about its fingertips, and the search over them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from hug_grasp.execution.grasp_sim import RobotGraspSim
from hug_grasp.execution.moves import MOVES, Move, move_transform
from hug_grasp.execution.plan import PlanLimits
from hug_grasp.execution.search import search_grasp
from hug_grasp.io.robot_grasps import RobotGrasps
from hug_grasp.robots.config import load_robot_hand

BOX = """<mujoco><worldbody><body name="box" pos="0 0 0.03"><freejoint/>
<geom type="box" size="0.03 0.03 0.03" mass="0.1"/></body></worldbody></mujoco>
"""


def test_moves_turn_about_the_centre_and_shift_along_the_approach() -> None:
    """The identity is the identity; a spin leaves the centre and the approach axis where they
    are; a tilt turns the approach by its angle about the centre; ``along`` shifts by it."""
    rng = np.random.default_rng(0)
    centre = rng.normal(size=3)
    approach = rng.normal(size=3)
    a = approach / np.linalg.norm(approach)
    palm_x = rng.normal(size=3)
    assert np.allclose(move_transform(Move(), centre, approach, palm_x), np.eye(4))
    assert MOVES[0] == Move()
    assert len(set(MOVES)) == len(MOVES)

    def apply(D: np.ndarray, p: np.ndarray) -> np.ndarray:
        return D[:3, :3] @ p + D[:3, 3]

    spin = move_transform(Move(spin_deg=30.0), centre, approach, palm_x)
    assert np.allclose(apply(spin, centre), centre)
    assert np.allclose(apply(spin, centre + a), centre + a)
    assert Rotation.from_matrix(spin[:3, :3]).magnitude() == pytest.approx(np.deg2rad(30.0))
    for tilt in (Move(tilt_u_deg=15.0), Move(tilt_v_deg=-15.0)):
        D = move_transform(tilt, centre, approach, palm_x)
        assert np.allclose(apply(D, centre), centre)
        assert np.degrees(np.arccos(np.clip(a @ D[:3, :3] @ a, -1, 1))) == pytest.approx(15.0)
    deeper = move_transform(Move(along_m=-0.01), centre, approach, palm_x)
    assert np.allclose(deeper[:3, :3], np.eye(3))
    assert np.allclose(deeper[:3, 3], -0.01 * a)
    # The palm's x along the approach: any perpendicular still gives a proper rotation.
    D = move_transform(Move(tilt_u_deg=10.0), centre, a, 2 * a)
    assert np.allclose(D[:3, :3] @ D[:3, :3].T, np.eye(3))
    assert np.linalg.det(D[:3, :3]) == pytest.approx(1.0)


def test_a_search_with_nothing_to_hold_tries_every_move(tmp_path: Path) -> None:
    """A grasp 40 cm above the box: no move lifts it; every move is simulated, and the identity's
    outcome (a drop) is what is reported."""
    (tmp_path / "object.xml").write_text(BOX)
    config = load_robot_hand("wuji")
    sim = RobotGraspSim(tmp_path / "object.xml", config, None)
    q_open = np.asarray(config.open, float)
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])  # palm down
    T[2, 3] = 0.4
    T_pre = T.copy()
    T_pre[2, 3] += 0.05
    grasps = RobotGrasps(
        config.name, config.joints, q_open[None], q_open[None], T[None], T_pre[None],
        np.zeros((1, len(config.tip_links))), np.ones(1, bool), "world",
    )  # fmt: skip
    moves = (Move(), Move(spin_deg=15.0))
    found = search_grasp(sim, grasps, 0, config, PlanLimits(lift_m=0.2), clear_object_m=None, moves=moves)
    assert found.move == -1
    assert found.tried == 2
    assert found.pose is None
    assert not found.outcome.success
    assert found.outcome.stage == "drop"
    assert found.outcome.object_rise_m == pytest.approx(0.0, abs=1e-3)
    tips = sim.planned_tip_positions(T, q_open)
    assert tips.shape == (len(config.tip_links), 3)
    assert (tips[:, 2] > 0.2).all()
