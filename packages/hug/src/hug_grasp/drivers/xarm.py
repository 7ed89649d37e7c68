"""UFactory xArm through ``xarm-python-sdk`` (``XArmAPI``): servo the tool to Cartesian poses.

Poses go out as ``set_servo_cartesian([x, y, z, roll, pitch, yaw])`` in millimetres and
radians (mode 1, servo), which executes only the latest command and is meant to be streamed at
about 100 Hz. ``stop`` puts the arm in state 4 (stop).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from hug_grasp.drivers.interfaces import Device
from hug_grasp.errors import InputError


def pose_to_xarm(T: np.ndarray) -> list[float]:
    """4 x 4 metres -> [x, y, z] mm + extrinsic roll, pitch, yaw (radians), xArm's convention."""
    rpy = Rotation.from_matrix(T[:3, :3]).as_euler("xyz")
    return [*(np.asarray(T[:3, 3]) * 1000.0).tolist(), *rpy.tolist()]


class XArm(Device):
    """The xArm as an ``Arm``; the SDK object is an ``XArmAPI``."""

    def __init__(self, ip: str | None = None, api=None, dry_run: bool = True) -> None:
        super().__init__(api, dry_run)
        self.ip = ip

    def open_sdk(self):
        if not self.ip:
            raise InputError("ip: required to talk to the xArm controller", param="ip")
        try:
            from xarm.wrapper import XArmAPI  # pyright: ignore[reportMissingImports]  # optional SDK
        except ImportError:
            raise InputError("xarm: needs xarm-python-sdk (pip install 'hug-grasp[xarm]')") from None
        return XArmAPI(self.ip, is_radian=True)

    def on_connect(self) -> None:
        if not getattr(self.sdk, "connected", True):
            raise InputError(f"xarm {self.ip}: cannot connect (check the address and the network)")
        for call, args in (
            ("clean_error", ()),
            ("motion_enable", (True,)),
            ("set_mode", (1,)),
            ("set_state", (0,)),
        ):
            code = self.send(call, *args)
            if code not in (0, None):
                raise InputError(f"xarm {self.ip}: {call} failed with code {code}")

    def move_to(self, T_base_tool: np.ndarray) -> None:
        code = self.send("set_servo_cartesian", pose_to_xarm(T_base_tool), is_radian=True)
        if code not in (0, None):
            raise RuntimeError(f"xarm: set_servo_cartesian returned {code}")

    def stop(self) -> None:
        if self.sdk is not None or self.dry_run:
            self.send("set_state", 4)
