"""Executing one predicted grasp on a robot, as a library: the devices of a robot setup, the
grasp retargeted and planned, the plan run through the safety layer, the records written.

    setup = RobotSetup("xarm-ability", send=False, ip="192.168.1.10", T_base_camera=T)
    record = execute_prediction(prediction, frame, mano_hand, setup, Path("out"))

``RobotSetup`` is the configuration, :func:`connect_devices` the factory (LeRobot-style: one
place knows which driver a robot name means), :func:`execute_prediction` the session. Real
robots stay in dry-run unless ``send``; the safety layer clamps joints, joint steps, wrist steps
and the workspace, and stops on any exception or a missed heartbeat (``drivers/safety.py``).
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, cast

import numpy as np

from hug_grasp.drivers.interfaces import Arm, Hand
from hug_grasp.drivers.safety import Limits, Safety
from hug_grasp.errors import InputError
from hug_grasp.execution.clear import ESTIMATE_OBJECT_M
from hug_grasp.execution.clearance import MAX_DEPTH_M, SupportClearance
from hug_grasp.execution.plan import PlanLimits, closing_targets, plan_grasp
from hug_grasp.execution.run import execute
from hug_grasp.execution.verify import GraspVerifier
from hug_grasp.io.execution import write_execution, write_plan
from hug_grasp.io.robot_grasps import write_robot_grasps
from hug_grasp.perception.observed_object import observe_object
from hug_grasp.retarget.grasps import retarget_grasps
from hug_grasp.retarget.solver import RobotHand
from hug_grasp.robots.config import RobotHandConfig, load_robot_hand

if TYPE_CHECKING:
    from hug_grasp.drivers.mujoco_sim import MujocoRobot

# Robot name -> its hand (None: the floating hand in MuJoCo, any hand).
ROBOTS = {"sim": None, "xarm-ability": "ability", "nero-wuji": "wuji"}


@dataclass(frozen=True)
class RobotSetup:
    """Which robot, how to reach it, and where the camera sits in its base frame."""

    robot: str = "sim"  # a ROBOTS name
    sim_hand: str = "ability"  # the hand of robot "sim": a shipped name or a config
    send: bool = False  # really command real hardware (else dry-run)
    port: str | None = None  # Ability hand serial port
    ip: str | None = None  # xArm controller address
    channel: str = "can0"  # NERO CAN channel
    T_base_camera: np.ndarray | None = None  # 4x4; required to send to a real arm
    workspace_m: float = 1.5  # the wrist stays inside this cube (half side) around the base
    force: bool = False  # execute a grasp even when none is reachable and clear of the support
    verify: bool = True  # simulate the candidates on the observed object first (execution/verify.py)
    clear: bool = True  # ... each cleared out of it first (execution/clear.py)
    search: int = 16  # when none lifts it, try the first `search` moves of each (execution/search.py)

    @property
    def hand_name(self) -> str:
        return ROBOTS[self.robot] or self.sim_hand

    @property
    def dry_run(self) -> bool:
        return self.robot != "sim" and not self.send

    def check(self) -> None:
        if self.robot not in ROBOTS:
            raise InputError(f"robot: expected one of {', '.join(ROBOTS)}, got {self.robot!r}", param="robot")
        if self.send and self.robot != "sim" and self.T_base_camera is None:
            raise InputError(
                "T_base_camera: required to send to a real arm (where the camera sits in its base frame)",
                param="T_base_camera",
            )


def connect_devices(setup: RobotSetup, config: RobotHandConfig, dt: float) -> tuple[Arm, Hand]:
    """(arm, hand) devices of the setup, connected (the same object for the simulated robot).
    The hand applies ``force_close.max_effort`` (motor current, A) when the config sets one."""
    max_effort = config.force_close.get("max_effort")
    if setup.robot == "sim":
        from hug_grasp.drivers.mujoco_sim import MujocoRobot

        arm = hand = MujocoRobot(config, dt)
    elif setup.robot == "xarm-ability":
        from hug_grasp.drivers.ability import AbilitySerialHand
        from hug_grasp.drivers.xarm import XArm

        arm, hand = (
            XArm(setup.ip, dry_run=not setup.send),
            AbilitySerialHand(
                config.joints, port=setup.port, dry_run=not setup.send, max_effort_a=max_effort
            ),
        )
    else:
        from hug_grasp.drivers.nero import NeroArm
        from hug_grasp.drivers.wuji import WujiHand

        arm, hand = (
            NeroArm(setup.channel, dry_run=not setup.send),
            WujiHand(config.joints, dry_run=not setup.send, max_effort_a=max_effort),
        )
    for device in {id(arm): arm, id(hand): hand}.values():
        device.connect()
    return arm, hand


def choose_grasp(
    retargeted,
    *,
    force: bool = False,
    support_depth_m: np.ndarray | None = None,
    max_depth_m: float = MAX_DEPTH_M,
    holds: Callable[[int], bool] | None = None,
    search: Callable[[int], bool] | None = None,
) -> int:
    """The row to execute: the best-ranked grasp (rows are in rank order) that the hand reaches
    and, when ``support_depth_m`` is given, that puts the hand at most ``max_depth_m`` through
    the support surface; with ``holds`` (a ``verify.GraspVerifier``), the first of those that
    holds in simulation, else (with ``search``, ``GraspVerifier.search``) the first of them that
    one of its moves makes hold, else still the first of them. When none qualifies, an ``InputError``
    that says which test failed, unless ``force``: then the best-ranked reachable one, or row 0
    when none is reachable."""
    reachable = np.asarray(retargeted.reachable, bool)
    depth = np.zeros(len(reachable)) if support_depth_m is None else np.asarray(support_depth_m)
    chosen = np.flatnonzero(reachable & (depth <= max_depth_m))
    if chosen.size:
        held = None if holds is None else next((int(r) for r in chosen if holds(int(r))), None)
        if held is None and search is not None:
            held = next((int(r) for r in chosen if search(int(r))), None)
        return int(chosen[0]) if held is None else held
    if force:
        return int(np.flatnonzero(reachable)[0]) if reachable.any() else 0
    if reachable.any():
        raise InputError(
            f"no reachable grasp stays clear of the support surface (the shallowest of "
            f"{int(reachable.sum())} puts the hand {depth[reachable].min() * 1000:.1f} mm into it, "
            f"{max_depth_m * 1000:.0f} mm allowed); force executes the best-ranked reachable one anyway"
        )
    worst_tip = retargeted.tip_error_m.max(axis=1)
    raise InputError(
        f"no predicted grasp is reachable by this hand (smallest worst-fingertip residual "
        f"{worst_tip.min() * 1000:.1f} mm over {len(worst_tip)} grasps); "
        "force executes the best-ranked one anyway"
    )


def execute_prediction(prediction, frame, mano_hand, setup: RobotSetup, output: Path) -> dict:
    """Retarget ``prediction``'s grasps to the setup's hand; plan the best-ranked one it reaches
    clear of the support surface that lifts the observed object in simulation (with
    ``setup.verify``; else, or when none does, the best-ranked clear one), its pose first
    cleared out of the observed object (with ``setup.clear``): pre-grasp, approach,
    force-close, lift; run it through the safety layer and write OUT/robot_grasps.npz,
    OUT/plan.npz and OUT/execution.json; returns the execution record."""
    setup.check()
    hand = RobotHand(load_robot_hand(setup.hand_name))
    config = hand.config
    retargeted = retarget_grasps(prediction.grasps, mano_hand, hand)
    # Both in the camera frame: the grasps (prediction.grasps.frame) and the estimated support.
    depth = (
        None
        if prediction.support is None
        else SupportClearance(config).depths_m(retargeted, *prediction.support)
    )
    verifier = None
    if setup.verify and prediction.support is not None and prediction.object_points is not None:
        # No volume to simulate: choose without it (execution.json: verified null).
        with contextlib.suppress(InputError):
            observed = observe_object(prediction.object_points, prediction.support)
            clear_m = ESTIMATE_OBJECT_M if setup.clear else None
            verifier = GraspVerifier(
                retargeted, observed, config, clear_object_m=clear_m, search=setup.search
            )
    search = None if verifier is None or not verifier.moves else verifier.search
    row = choose_grasp(retargeted, force=setup.force, support_depth_m=depth, holds=verifier, search=search)
    tried = None if verifier is None else verifier.outcomes.get(row)
    pose = None if verifier is None else verifier.poses.get(row)
    executed = retargeted if verifier is None else verifier.executed(row)
    limits = PlanLimits()
    q_close = closing_targets(retargeted.q[row], retargeted.q_pregrasp[row], config)
    plan = plan_grasp(executed, row, config, limits, q_close)
    arm, hand_device = connect_devices(setup, config, limits.dt)
    if setup.robot == "sim":
        T_base_frame = frame.T_world_camera if frame.T_world_camera is not None else np.eye(4)
    else:
        T_base_frame = setup.T_base_camera if setup.T_base_camera is not None else np.eye(4)
    w = setup.workspace_m
    safety = Safety(
        Limits(
            config.lower,
            config.upper,
            max_joint_step=2 * limits.joint_rad_s * limits.dt,
            workspace_min=np.full(3, -w),
            workspace_max=np.full(3, w),
            max_linear_step=2 * max(limits.linear_m_s, limits.lift_m_s) * limits.dt,
        ),
        [arm, hand_device],
    )
    report = execute(
        plan, hand_device, arm, safety, T_base_frame, realtime=setup.send and setup.robot != "sim"
    )
    output.mkdir(parents=True, exist_ok=True)
    write_robot_grasps(output / "robot_grasps.npz", retargeted, source=str(frame.path))
    write_plan(output / "plan.npz", plan, setup.robot, config.name, config.joints)
    record = {
        "robot": setup.robot,
        "hand": config.name,
        "dry_run": setup.dry_run,
        "commands": report.commands,
        "completed": report.completed,
        "stopped_reason": report.stopped_reason,
        "duration_s": plan.duration,
        "phases": plan.phases,
        "grasp": row,
        "reachable": bool(retargeted.reachable[row]),
        "tip_error_m": retargeted.tip_error_m[row].tolist(),
        "support_depth_m": None if depth is None else float(depth[row]),
        # Simulated on the observed object before: whether it held (None: not simulated), how
        # many candidates were tried.
        "verified": None if tried is None else tried.success,
        "verify_stage": None if tried is None else tried.stage,
        # How deep its planned pose reaches into the observed object (None: not simulated).
        "verify_object_penetration_m": None if tried is None else tried.object_penetration_m,
        "verified_candidates": 0 if verifier is None else len(verifier.outcomes),
        # The move that made it lift the observed object, its index in execution/moves.py's
        # MOVES (None: not moved, as retargeted).
        "search_move": None if verifier is None else verifier.search_move(row),
        # Its pose cleared out of the observed object before (None: as retargeted).
        "cleared_opened": None if pose is None else pose.opened,
        "cleared_back_m": None if pose is None else pose.backed_m,
        "cleared_left_m": None if pose is None else pose.depth_m,
        "max_joint_clamp_rad": report.max_joint_clamp_rad,
        "max_tracking_error_rad": report.max_tracking_error_rad,
        "max_position_clamp_m": report.max_position_clamp_m,
    }
    if setup.robot == "sim":
        palm = cast("MujocoRobot", arm).palm_pose()[:3, 3]  # the simulated robot's
        record["final_palm_error_m"] = float(np.linalg.norm(palm - (T_base_frame @ plan.T_robot[-1])[:3, 3]))
    write_execution(output / "execution.json", record)
    return record
