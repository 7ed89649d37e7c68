"""The execution plan: phases in order, velocity limits kept, pre-grasp and lift where they belong."""

from __future__ import annotations

import itertools

import numpy as np
from scipy.spatial.transform import Rotation

from hug_grasp.execution.plan import PlanLimits, closing_targets, plan_grasp
from hug_grasp.io.robot_grasps import RobotGrasps
from hug_grasp.robots.config import load_robot_hand


def one_grasp(config) -> RobotGrasps:
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler("xyz", [0.3, -0.2, 1.0]).as_matrix()
    T[:3, 3] = [0.1, 0.0, 0.2]
    pre = T.copy()
    pre[:3, 3] += T[:3, :3] @ config.pregrasp_offset
    q = np.clip(config.open + 0.8, config.lower, config.upper)
    return RobotGrasps(
        config.name,
        config.joints,
        q[None],
        config.open[None],
        T[None],
        pre[None],
        np.zeros((1, 5)),
        np.ones(1, bool),
        "world",
    )


def test_plan_phases_limits_and_lift() -> None:
    config = load_robot_hand("ability")
    rg = one_grasp(config)
    limits = PlanLimits(linear_m_s=0.1, angular_rad_s=1.0, joint_rad_s=1.5, lift_m=0.5, lift_m_s=0.25)
    plan = plan_grasp(rg, 0, config, limits)
    names = list(plan.phases)
    assert names == ["pregrasp", "approach", "close", "lift"]
    assert all(plan.phases[a][1] == plan.phases[b][0] for a, b in itertools.pairwise(names))
    assert np.all(np.diff(plan.t) > 0)
    assert np.allclose(plan.T_robot[0], rg.T_pregrasp[0])
    dt = np.diff(plan.t)
    speed = np.linalg.norm(np.diff(plan.T_robot[:, :3, 3], axis=0), axis=1) / dt
    assert speed.max() <= 0.25 + 1e-9  # the lift is the fastest phase
    assert (np.abs(np.diff(plan.q, axis=0)) / dt[:, None]).max() <= 1.5 + 1e-9
    # The grasp pose is reached at the end of the approach, then lifted 0.5 m straight up.
    k = np.searchsorted(plan.t, plan.phases["approach"][1])
    assert np.allclose(plan.T_robot[k], rg.T_robot[0])
    assert np.allclose(plan.q[k], rg.q[0])
    assert np.allclose(plan.T_robot[-1][:3, 3] - rg.T_robot[0][:3, 3], [0, 0, 0.5])
    assert np.allclose(plan.q[-1], closing_targets(rg.q[0], rg.q_pregrasp[0], config))
    assert (plan.q >= config.lower - 1e-12).all()
    assert (plan.q <= config.upper + 1e-12).all()


def test_the_best_ranked_reachable_grasp_clear_of_the_support_is_executed_else_refused() -> None:
    import dataclasses

    import pytest

    from hug_grasp.errors import InputError
    from hug_grasp.execution.session import choose_grasp

    rg = one_grasp(load_robot_hand("ability"))
    three = dataclasses.replace(
        rg,
        tip_error_m=np.array([[0.05] * 5, [0.01] * 5, [0.0] * 5]),
        reachable=np.array([False, True, True]),
    )
    assert choose_grasp(three) == 1  # rows are in rank order: the first reachable one
    none = dataclasses.replace(three, reachable=np.zeros(3, bool))
    with pytest.raises(InputError, match=r"smallest worst-fingertip residual 0\.0 mm over 3 grasps"):
        choose_grasp(none)
    assert choose_grasp(none, force=True) == 0
    # Measured against the support: the best-ranked reachable grasp clear of it (5 mm allowed).
    assert choose_grasp(three, support_depth_m=np.array([0.0, 0.02, 0.004])) == 2
    deep = np.array([0.0, 0.02, 0.031])
    with pytest.raises(InputError, match=r"shallowest of 2 puts the hand 20\.0 mm into it"):
        choose_grasp(three, support_depth_m=deep)
    assert choose_grasp(three, force=True, support_depth_m=deep) == 1  # forced: the best reachable
    # Verified in simulation: the first candidate that holds, simulated in rank order and no
    # further; when none holds, still the best-ranked candidate.
    four = dataclasses.replace(
        rg, tip_error_m=np.zeros((4, 5)), reachable=np.array([False, True, True, True])
    )
    tried: list[int] = []

    def holds_from_row_2(row: int) -> bool:
        tried.append(row)
        return row >= 2

    assert choose_grasp(four, holds=holds_from_row_2) == 2
    assert tried == [1, 2]  # the unreachable row 0 is not simulated, row 3 is not needed
    assert choose_grasp(four, holds=lambda row: False) == 1
    clear_of_1 = np.array([0.0, 0.02, 0.0, 0.0])  # row 1 goes into the table: not a candidate
    assert choose_grasp(four, support_depth_m=clear_of_1, holds=lambda row: row == 1) == 2
    # Searched when none holds as it is: every candidate as it is first, then their moves in
    # rank order; not searched when one holds.
    calls: list[tuple[str, int]] = []

    def as_is(row: int) -> bool:
        calls.append(("as is", row))
        return False

    def moved(row: int) -> bool:
        calls.append(("moved", row))
        return row == 3

    assert choose_grasp(four, holds=as_is, search=moved) == 3
    assert calls == [("as is", 1), ("as is", 2), ("as is", 3), ("moved", 1), ("moved", 2), ("moved", 3)]
    calls.clear()
    assert choose_grasp(four, holds=lambda row: row == 2, search=moved) == 2
    assert not calls
    assert choose_grasp(four, holds=as_is, search=lambda row: False) == 1  # none: the best-ranked


def test_robot_grasps_select_keeps_every_per_grasp_field_in_step() -> None:
    import dataclasses

    rg = one_grasp(load_robot_hand("wuji"))
    three = dataclasses.replace(
        rg,
        q=np.repeat(rg.q, 3, axis=0) + np.arange(3)[:, None],
        q_pregrasp=np.repeat(rg.q_pregrasp, 3, axis=0),
        T_robot=np.repeat(rg.T_robot, 3, axis=0),
        T_pregrasp=np.repeat(rg.T_pregrasp, 3, axis=0),
        tip_error_m=np.arange(15.0).reshape(3, 5),
        reachable=np.array([True, False, True]),
        object_id=np.array(["a", "b", "c"]),
    )
    for index in ([2, 0], slice(1, 2), np.array([False, True, True])):
        part = three.select(index)
        rows = np.arange(3)[index]
        assert np.array_equal(part.q[:, 0] - three.q[0, 0], rows)
        assert np.array_equal(part.tip_error_m, three.tip_error_m[rows])
        assert list(part.object_id) == [["a", "b", "c"][r] for r in rows]
        assert np.array_equal(part.reachable, three.reachable[rows])
        assert part.robot == three.robot
