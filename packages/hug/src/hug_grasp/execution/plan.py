"""The execution plan of one retargeted grasp (docs/formats.md, ``hug.plan``): a timed trajectory.

Phases, each as long as its slowest coordinate needs under the velocity limits:
1. ``pregrasp``: the robot hand at the pre-grasp pose, fingers open (a short hold);
2. ``approach``: wrist interpolated linearly (position) and by slerp (rotation) to the grasp
   pose, fingers from open to the retargeted angles;
3. ``close``: every actuated joint pushed ``force_close.delta`` further in its closing direction
   (the sign of grasp − open), within its limits, so the fingers press on the object;
4. ``lift``: the wrist raised ``lift_m`` along the world's +z, fingers held.
Poses are in the grasps' frame; for camera-frame grasps, "up" is the world z seen from the
camera (``T_world_camera``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from hug_grasp.io.robot_grasps import RobotGrasps
from hug_grasp.robots.config import RobotHandConfig


@dataclass(frozen=True)
class PlanLimits:
    linear_m_s: float = 0.10  # wrist translation speed
    angular_rad_s: float = 1.0  # wrist rotation speed
    joint_rad_s: float = 1.5  # finger joint speed
    hold_s: float = 0.2  # at the pre-grasp
    lift_m: float = 0.5
    lift_m_s: float = 0.25  # wrist speed while lifting
    dt: float = 0.01  # sample spacing of the trajectory


@dataclass
class Plan:
    t: np.ndarray  # (K,) seconds from the start
    T_robot: np.ndarray  # (K, 4, 4) robot hand frame in the grasps' frame
    q: np.ndarray  # (K, n) actuated joint targets, radians
    phases: dict[str, tuple[float, float]] = field(default_factory=dict)  # name -> (start, end) s

    @property
    def duration(self) -> float:
        return float(self.t[-1])


def closing_targets(q_grasp: np.ndarray, q_open: np.ndarray, config: RobotHandConfig) -> np.ndarray:
    """The force-close joint targets: ``delta`` further along each joint's closing direction."""
    direction = np.sign(q_grasp - q_open)
    direction[direction == 0] = 1.0
    return np.clip(q_grasp + direction * float(config.force_close["delta"]), config.lower, config.upper)


def _segment(t0: float, duration: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Sample fractions of a segment (excluding its start), at least one."""
    n = max(1, int(np.ceil(duration / dt)))
    return np.linspace(0, 1, n + 1)[1:], t0 + duration * np.linspace(0, 1, n + 1)[1:]


def plan_grasp(
    rg: RobotGrasps,
    k: int,
    config: RobotHandConfig,
    limits: PlanLimits = PlanLimits(),
    q_close: np.ndarray | None = None,
) -> Plan:
    """The plan of row ``k`` of a retargeted-grasps file; ``q_close``: the force-close targets
    (default: ``closing_targets`` of the row's grasp; ``execution/clear.py`` passes those of
    the grasp before it was cleared)."""
    T_pre, T_grasp = rg.T_pregrasp[k], rg.T_robot[k]
    q_open, q_grasp = rg.q_pregrasp[k], rg.q[k]
    q_close = closing_targets(q_grasp, q_open, config) if q_close is None else q_close
    up = np.array([0.0, 0.0, 1.0])
    if rg.frame == "camera" and rg.T_world_camera is not None:
        up = np.asarray(rg.T_world_camera)[:3, :3].T @ up
    T_lift = T_grasp.copy()
    T_lift[:3, 3] += limits.lift_m * up

    times, poses, joints, phases = [0.0], [T_pre], [q_open], {}

    def add(name: str, T_a, T_b, q_a, q_b, minimum: float = 0.0, speed: float = limits.linear_m_s) -> None:
        t0 = times[-1]
        angle = (Rotation.from_matrix(T_b[:3, :3]) * Rotation.from_matrix(T_a[:3, :3]).inv()).magnitude()
        linear = np.linalg.norm(T_b[:3, 3] - T_a[:3, 3]) / speed
        joint = np.abs(q_b - q_a).max(initial=0) / limits.joint_rad_s
        duration = max(minimum, linear, angle / limits.angular_rad_s, joint)
        fractions, stamps = _segment(t0, duration, limits.dt)
        slerp = Slerp([0, 1], Rotation.from_matrix(np.stack([T_a[:3, :3], T_b[:3, :3]])))
        for s, stamp in zip(fractions, stamps, strict=True):
            T = np.eye(4)
            T[:3, :3] = slerp([s]).as_matrix()[0]
            T[:3, 3] = (1 - s) * T_a[:3, 3] + s * T_b[:3, 3]
            times.append(float(stamp))
            poses.append(T)
            joints.append((1 - s) * q_a + s * q_b)
        phases[name] = (t0, times[-1])

    add("pregrasp", T_pre, T_pre, q_open, q_open, minimum=limits.hold_s)
    add("approach", T_pre, T_grasp, q_open, q_grasp)
    add("close", T_grasp, T_grasp, q_grasp, q_close)
    add("lift", T_grasp, T_lift, q_close, q_close, speed=limits.lift_m_s)
    return Plan(np.array(times), np.stack(poses), np.stack(joints), phases)
