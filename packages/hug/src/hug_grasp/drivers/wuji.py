"""WUJI hand through ``wujihandpy``: 20 joint targets as a (5, 4) array (fingers x joints)."""

from __future__ import annotations

import numpy as np

from hug_grasp.drivers.interfaces import DryRunLog
from hug_grasp.errors import InputError


class WujiHand:
    def __init__(self, joint_names: list[str], serial_number: str | None = None, device=None,
                 dry_run: bool = True) -> None:  # fmt: skip
        expected = [f"finger{i}_joint{j}" for i in range(1, 6) for j in range(1, 5)]
        if [n.removeprefix("right_").removeprefix("left_") for n in joint_names] != expected:
            raise InputError("wuji: expected the 20 joints finger1_joint1 .. finger5_joint4 in order")
        self.joint_names, self.serial_number, self.device, self.dry_run = (
            joint_names,
            serial_number,
            device,
            dry_run,
        )
        self.log = DryRunLog()

    def connect(self) -> None:
        if self.dry_run:
            return
        if self.device is None:
            try:
                import wujihandpy
            except ImportError:
                raise InputError("wuji: needs wujihandpy (pip install 'hug-grasp[wuji]')") from None
            try:
                self.device = wujihandpy.Hand(serial_number=self.serial_number)
            except Exception as exc:  # the SDK raises its own types for USB errors
                raise InputError(f"wuji: cannot connect ({exc})") from None
        self.device.write_joint_enabled(True)

    def command(self, q: np.ndarray) -> None:
        targets = np.asarray(q, np.float64).reshape(5, 4)
        if self.dry_run:
            self.log.record("write_joint_target_position", targets)
        else:
            self.device.write_joint_target_position(targets)

    def read(self) -> np.ndarray | None:
        return None if self.dry_run else np.asarray(self.device.read_joint_actual_position()).reshape(20)

    def stop(self) -> None:
        if not self.dry_run and self.device is not None:
            self.device.write_joint_enabled(False)
