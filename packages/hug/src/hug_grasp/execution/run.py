"""Running a plan on devices: one command per plan sample, through the safety layer."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from hug_grasp.drivers.interfaces import Arm, Hand
from hug_grasp.drivers.safety import Safety
from hug_grasp.execution.plan import Plan


@dataclass
class ExecutionReport:
    commands: int
    completed: bool
    stopped_reason: str | None
    max_joint_clamp_rad: float  # largest change the safety layer made to a joint command
    max_position_clamp_m: float  # ... to a wrist position


def execute(
    plan: Plan, hand: Hand, arm: Arm | None, safety: Safety, T_base_frame: np.ndarray, realtime: bool = True
) -> ExecutionReport:
    """Send every sample of ``plan`` (poses in the plan's frame, mapped to the arm base by
    ``T_base_frame``): wrist first, then fingers, a heartbeat per sample; at the plan's pace
    when ``realtime``. Any exception stops the devices (``Safety.guard``) and propagates."""
    start = time.monotonic()
    count, joint_clamp, position_clamp = 0, 0.0, 0.0
    with safety.guard():
        for k in range(len(plan.t)):
            if safety.stopped:
                break
            if realtime:
                time.sleep(max(0.0, start + plan.t[k] - time.monotonic()))
            wanted = T_base_frame @ plan.T_robot[k]
            if arm is not None:
                sent = safety.pose(wanted)
                position_clamp = max(position_clamp, float(np.linalg.norm(sent[:3, 3] - wanted[:3, 3])))
                arm.move_to(sent)
            q = safety.joints(plan.q[k])
            joint_clamp = max(joint_clamp, float(np.abs(q - plan.q[k]).max()))
            hand.command(q)
            safety.heartbeat()
            count += 1
    return ExecutionReport(
        count, count == len(plan.t) and not safety.stopped, safety.stopped_reason, joint_clamp, position_clamp
    )
