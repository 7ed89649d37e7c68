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
    # largest |measured - commanded| joint angle over the run, judged one command late (the
    # hand reports where it is, not where it was sent); None when the hand reports no positions
    max_tracking_error_rad: float | None = None


def execute(
    plan: Plan,
    hand: Hand,
    arm: Arm | None,
    safety: Safety,
    T_base_frame: np.ndarray,
    *,
    realtime: bool = True,
) -> ExecutionReport:
    """Send every sample of ``plan`` (poses in the plan's frame, mapped to the arm base by
    ``T_base_frame``): wrist first, then fingers, a heartbeat per sample; at the plan's pace
    when ``realtime``. Any exception stops the devices (``Safety.guard``) and propagates."""
    start = time.monotonic()
    count, joint_clamp, position_clamp, tracking = 0, 0.0, 0.0, None
    previous: np.ndarray | None = None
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
            measured = hand.read()
            if measured is not None and previous is not None:
                error = float(np.nanmax(np.abs(measured - previous), initial=0.0))
                tracking = error if tracking is None else max(tracking, error)
            previous = q
            safety.heartbeat()
            count += 1
    completed = count == len(plan.t) and not safety.stopped
    return ExecutionReport(count, completed, safety.stopped_reason, joint_clamp, position_clamp, tracking)
