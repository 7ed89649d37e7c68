"""The robot-hand simulation's kinematic check of a planned grasp pose against the table."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from hug_grasp.execution.grasp_sim import RobotGraspSim
from hug_grasp.io.robot_grasps import RobotGrasps
from hug_grasp.robots.config import load_robot_hand

BOX = """<mujoco><worldbody><body name="box" pos="0 0 0.03"><freejoint/>
<geom type="box" size="0.03 0.03 0.03" mass="0.1"/></body></worldbody></mujoco>
"""


@pytest.mark.parametrize("name", ["ability", "wuji"])
def test_table_penetration_grows_one_to_one_as_the_hand_is_lowered(tmp_path: Path, name: str) -> None:
    """Far above the table the planned pose is clear (0); once in, lowering the hand by 1 cm
    puts it 1 cm deeper, whatever the pose (a rotated palm, half-closed fingers), and no
    shallower past the table box's middle (MuJoCo's signed distance would turn there)."""
    (tmp_path / "object.xml").write_text(BOX)
    config = load_robot_hand(name)
    sim = RobotGraspSim(tmp_path / "object.xml", config, None)
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])  # palm turned over, away from the box
    T[:3, 3] = [0.3, 0.0, 0.5]
    q = 0.5 * (config.lower + config.upper)
    assert sim.planned_table_penetration(T, q) == 0.0
    depths = []
    for z in (0.0, -0.01, -0.02):
        T[2, 3] = z
        depths.append(sim.planned_table_penetration(T, q))
    assert depths[0] > 0
    assert np.diff(depths) == pytest.approx([0.01, 0.01], abs=1e-4)
    # Shallow (well within the 4 cm table), MuJoCo's own signed distance agrees.
    T[2, 3] = depths[0] - 0.005  # raised to 5 mm deep
    depth = sim.planned_table_penetration(T, q)
    assert depth == pytest.approx(0.005, abs=1e-4)
    fromto = np.zeros(6)
    closest = min(
        mujoco.mj_geomDistance(sim.model, sim.data, g, sim.table, 0.2, fromto) for g in sim.hand.geoms
    )
    assert depth == pytest.approx(-closest, abs=1e-4)
    # The check leaves the simulation as it found it: the next run starts from the settled scene.
    assert sim.object_rest_pose[2, 3] == pytest.approx(0.03, abs=2e-3)


SLAB = """<mujoco><worldbody><body name="slab" pos="0 0 0.02"><freejoint/>
<geom type="box" size="0.25 0.25 0.02" mass="0.5"/></body></worldbody></mujoco>
"""


@pytest.mark.parametrize("name", ["ability", "wuji"])
def test_object_penetration_is_the_table_check_one_slab_higher(tmp_path: Path, name: str) -> None:
    """A hand over a wide 4 cm slab reaches into it as deep as the same pose 4 cm lower reaches
    into the table (shallow, so the slab's top face is the nearest), and 0 when clear of it."""
    (tmp_path / "object.xml").write_text(SLAB)
    config = load_robot_hand(name)
    sim = RobotGraspSim(tmp_path / "object.xml", config, None)
    top = sim.object_rest_pose[2, 3] + 0.02
    assert top == pytest.approx(0.04, abs=1e-3)
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])  # palm turned over
    T[2, 3] = 0.5
    q = 0.5 * (config.lower + config.upper)
    assert sim.planned_object_penetration(T, q) == 0.0
    T[2, 3] = 0.0
    drop = sim.planned_table_penetration(T, q)  # how far the hand reaches below its origin
    for depth in (0.003, 0.006, 0.012):
        T[2, 3] = drop - depth
        assert sim.planned_table_penetration(T, q) == pytest.approx(depth, abs=1e-6)
        T[2, 3] += top
        assert sim.planned_object_penetration(T, q) == pytest.approx(depth, abs=3e-4)


@pytest.mark.parametrize("name", ["ability", "wuji"])
def test_a_pose_in_the_object_is_cleared_to_the_limit(tmp_path: Path, name: str) -> None:
    """execution/clear.py on the slab: an open hand 20 mm into it, approached from straight
    above, is backed off by exactly 10 mm (to the 10 mm allowed); a clear pose is left as it
    is; a half-closed hand comes out at most 10 mm deep, by no more opening or back-off than
    needed; the plan approaches the cleared pose and closes toward the retargeted grasp."""
    from hug_grasp.execution.clear import clear_grasp, cleared_plan
    from hug_grasp.execution.plan import PlanLimits, closing_targets

    (tmp_path / "object.xml").write_text(SLAB)
    config = load_robot_hand(name)
    sim = RobotGraspSim(tmp_path / "object.xml", config, None)
    top = sim.object_rest_pose[2, 3] + 0.02
    q_open = np.asarray(config.open, float)
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])  # palm turned over
    drop = sim.planned_table_penetration(T, q_open)  # the open hand's reach below its origin
    T[2, 3] = top + drop - 0.020  # 20 mm into the slab
    T_pre = T.copy()
    T_pre[2, 3] += 0.05
    assert sim.planned_object_penetration(T, q_open) == pytest.approx(0.020, abs=3e-4)
    pose = clear_grasp(sim, T, T_pre, q_open, q_open, max_object_m=0.01)
    assert pose.backed_m == pytest.approx(0.010, abs=3e-4)
    assert pose.depth_m == 0.0
    assert sim.planned_object_penetration(pose.T_robot, pose.q) <= 0.01 + 1e-5
    # Already clear (5 mm in): unchanged.
    T_in5 = T.copy()
    T_in5[2, 3] += 0.015
    same = clear_grasp(sim, T_in5, T_pre, q_open, q_open, max_object_m=0.01)
    assert same.opened == 0.0
    assert same.backed_m == 0.0
    assert np.array_equal(same.T_robot, T_in5)
    # Half-closed fingers, 20 mm in: cleared within the limit, minimally.
    q = 0.5 * (config.lower + config.upper)
    T[2, 3] = 0.0
    T[2, 3] = top + sim.planned_table_penetration(T, q) - 0.020
    T_pre[2, 3] = T[2, 3] + 0.05
    assert sim.planned_object_penetration(T, q) == pytest.approx(0.020, abs=3e-4)
    pose = clear_grasp(sim, T, T_pre, q, q_open, max_object_m=0.01)
    assert sim.planned_object_penetration(pose.T_robot, pose.q) <= 0.01 + 1e-5
    if pose.backed_m > 0:
        less = pose.T_robot.copy()
        less[2, 3] -= 0.0005
        assert sim.planned_object_penetration(less, pose.q) > 0.01
    else:
        assert 0 < pose.opened <= 1
        assert sim.planned_object_penetration(T, q + (pose.opened - 0.01) * (q_open - q)) > 0.01
    # The plan of that grasp: approaches the cleared pose, then closes as the retargeted grasp would.
    grasps = RobotGrasps(
        config.name, config.joints, q[None], q_open[None], T[None], T_pre[None],
        np.zeros((1, len(config.tip_links))), np.ones(1, bool), "world",
    )  # fmt: skip
    plan, cleared = cleared_plan(sim, grasps, 0, config, PlanLimits(), max_object_m=0.01)
    k_grasp = int(np.searchsorted(plan.t, plan.phases["approach"][1]))
    assert np.allclose(plan.T_robot[k_grasp], cleared.T_robot)
    assert np.allclose(plan.q[k_grasp], cleared.q)
    assert np.allclose(plan.q[-1], closing_targets(q, q_open, config))


def test_a_run_does_not_depend_on_the_run_before_it(tmp_path: Path) -> None:
    """Each run starts from the settled scene *and* the solver's warm start: a grasp that
    touches the box gives the same outcome, to the bit, before and after another grasp ran
    (restoring the physics alone, it differed by ~1e-14 m; a search keeps the first move
    that holds, so its first move must be the grasp as it ran alone)."""
    from hug_grasp.execution.plan import PlanLimits, plan_grasp

    (tmp_path / "object.xml").write_text(BOX)
    config = load_robot_hand("wuji")
    sim = RobotGraspSim(tmp_path / "object.xml", config, None)
    q = 0.5 * (config.lower + config.upper)
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])  # palm down, pressed onto the box's top
    T[:3, 3] = [0.0, 0.0, 0.06 + sim.planned_table_penetration(T, q) - 0.005]
    T_pre = T.copy()
    T_pre[2, 3] += 0.05
    rows = np.stack([T, T_pre])  # row 1: the grasp at its pre-grasp pose
    grasps = RobotGrasps(
        config.name, config.joints, np.stack([q, q]), np.stack([q, q]), rows,
        np.stack([T_pre, T_pre]), np.zeros((2, len(config.tip_links))), np.ones(2, bool), "world",
    )  # fmt: skip
    limits = PlanLimits(lift_m=0.1)
    first = sim.run(plan_grasp(grasps, 0, config, limits))
    assert first.penetration_depth_m > 0  # it touches: the contact solver is in play
    sim.run(plan_grasp(grasps, 1, config, limits))
    assert sim.run(plan_grasp(grasps, 0, config, limits)) == first
