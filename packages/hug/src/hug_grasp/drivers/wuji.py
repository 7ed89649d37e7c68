"""WUJI hand through ``wujihandpy``: 20 joint targets as a (5, 4) array (fingers x joints).

``force_close.max_effort`` becomes the hand's own joint effort limit (``write_joint_effort_limit``,
amperes of motor current, at most 3.5 A; the SDK's default is 1.5 A): the hand's firmware then
holds each joint's squeeze at that current however far the target lies inside the object."""

from __future__ import annotations

import numpy as np

from hug_grasp.drivers.interfaces import Device
from hug_grasp.errors import InputError

MAX_EFFORT_A = 3.5  # the highest joint effort limit the hand accepts


class WujiHand(Device):
    """The WUJI hand as a ``Hand``; the SDK object is a ``wujihandpy.Hand``."""

    def __init__(
        self,
        joint_names: list[str],
        serial_number: str | None = None,
        device=None,
        dry_run: bool = True,
        max_effort_a: float | None = None,
    ) -> None:
        expected = [f"finger{i}_joint{j}" for i in range(1, 6) for j in range(1, 5)]
        if [n.removeprefix("right_").removeprefix("left_") for n in joint_names] != expected:
            raise InputError("wuji: expected the 20 joints finger1_joint1 .. finger5_joint4 in order")
        if max_effort_a is not None and not 0 < max_effort_a <= MAX_EFFORT_A:
            raise InputError(
                f"force_close.max_effort: expected a current in (0, {MAX_EFFORT_A}] A for wuji, "
                f"got {max_effort_a!r}"
            )
        super().__init__(device, dry_run)
        self.joint_names, self.serial_number, self.max_effort_a = joint_names, serial_number, max_effort_a

    def open_sdk(self):
        try:
            import wujihandpy  # pyright: ignore[reportMissingImports]  # optional SDK
        except ImportError:
            raise InputError("wuji: needs wujihandpy (pip install 'hug-grasp[wuji]')") from None
        try:
            return wujihandpy.Hand(serial_number=self.serial_number)
        except Exception as exc:  # the SDK raises its own types for USB errors
            raise InputError(f"wuji: cannot connect ({exc})") from None

    def on_connect(self) -> None:
        if self.max_effort_a is not None:
            self.send("write_joint_effort_limit", float(self.max_effort_a))
        self.send("write_joint_enabled", True)

    def command(self, q: np.ndarray) -> None:
        self.send("write_joint_target_position", np.asarray(q, np.float64).reshape(5, 4))

    def read(self) -> np.ndarray | None:
        return None if self.dry_run else np.asarray(self.send("read_joint_actual_position")).reshape(20)

    def stop(self) -> None:
        if self.sdk is not None or self.dry_run:
            self.send("write_joint_enabled", False)
