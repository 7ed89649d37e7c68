"""AgileX NERO (7 DoF) through pyAgxArm, which is not on PyPI: used when it is importable."""

from __future__ import annotations

import numpy as np

from hug_grasp.drivers.interfaces import DryRunLog
from hug_grasp.drivers.xarm import pose_to_xarm
from hug_grasp.errors import InputError


class NeroArm:
    def __init__(self, channel: str = "can0", robot=None, dry_run: bool = True) -> None:
        self.channel, self.robot, self.dry_run = channel, robot, dry_run
        self.log = DryRunLog()

    def connect(self) -> None:
        if self.dry_run:
            return
        if self.robot is None:
            try:
                from pyAgxArm import AgxArmFactory, ArmModel, NeroFW, create_agx_arm_config
            except ImportError:
                raise InputError(
                    "nero: needs pyAgxArm (git clone agilexrobotics/pyAgxArm; pip install .)"
                ) from None
            cfg = create_agx_arm_config(
                robot=ArmModel.NERO, firmeware_version=NeroFW.DEFAULT, channel=self.channel
            )
            self.robot = AgxArmFactory.create_arm(cfg)
        self.robot.connect()
        self.robot.enable()

    def move_to(self, T_base_tool: np.ndarray) -> None:
        x, y, z, roll, pitch, yaw = pose_to_xarm(T_base_tool)
        pose = [x / 1000, y / 1000, z / 1000, roll, pitch, yaw]  # metres and radians
        if self.dry_run:
            self.log.record("move_p", pose)
        else:
            self.robot.move_p(pose)

    def stop(self) -> None:
        if not self.dry_run and self.robot is not None:
            self.robot.disable()
