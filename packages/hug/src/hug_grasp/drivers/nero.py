"""AgileX NERO (7 DoF) through pyAgxArm, which is not on PyPI: used when it is importable."""

from __future__ import annotations

import numpy as np

from hug_grasp.drivers.interfaces import Device
from hug_grasp.drivers.xarm import pose_to_xarm
from hug_grasp.errors import InputError


class NeroArm(Device):
    """The NERO arm as an ``Arm``; the SDK object is pyAgxArm's arm."""

    def __init__(self, channel: str = "can0", robot=None, dry_run: bool = True) -> None:
        super().__init__(robot, dry_run)
        self.channel = channel

    def open_sdk(self):
        try:
            from pyAgxArm import AgxArmFactory, ArmModel, NeroFW, create_agx_arm_config  # pyright: ignore[reportMissingImports]  # optional SDK
        except ImportError:
            raise InputError(
                "nero: needs pyAgxArm (git clone agilexrobotics/pyAgxArm; pip install .)"
            ) from None
        cfg = create_agx_arm_config(
            robot=ArmModel.NERO, firmeware_version=NeroFW.DEFAULT, channel=self.channel
        )
        return AgxArmFactory.create_arm(cfg)

    def on_connect(self) -> None:
        self.send("connect")
        self.send("enable")

    def move_to(self, T_base_tool: np.ndarray) -> None:
        x, y, z, roll, pitch, yaw = pose_to_xarm(T_base_tool)
        self.send("move_p", [x / 1000, y / 1000, z / 1000, roll, pitch, yaw])  # metres and radians

    def stop(self) -> None:
        if self.sdk is not None or self.dry_run:
            self.send("disable")
