"""Writing an execution's records: ``hug.plan`` (plan.npz) and ``hug.execution``
(execution.json), docs/formats.md §11a."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hug_grasp.io.atomic import write_json
from hug_grasp.io.npz import write_npz

PLAN_FORMAT, EXECUTION_FORMAT, VERSION = "hug.plan", "hug.execution", 1


def write_plan(path: Path, plan, robot: str, hand: str, joint_names: list[str]) -> Path:
    """The planned trajectory: times ``t`` (s), wrist poses ``T_robot`` (plan frame) and joints ``q``."""
    header = {"format": PLAN_FORMAT, "version": VERSION, "robot": robot, "hand": hand}
    arrays = {"t": plan.t, "T_robot": plan.T_robot, "q": plan.q, "joint_names": np.array(joint_names)}
    return write_npz(path, header, arrays)


def write_execution(path: Path, record: dict) -> None:
    """What happened: ``record`` holds the fields of §11a after ``format`` and ``version``."""
    write_json(path, {"format": EXECUTION_FORMAT, "version": VERSION, **record})
