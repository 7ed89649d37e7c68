"""The device interfaces the execution loop talks to (LeRobot-style: small and explicit), and
``Device``, the base every hardware driver builds on.

``Hand``, ``Arm`` and ``Camera`` are what the execution code asks of a device (``execute``,
``Safety``, ``connect_devices`` take them). ``Device`` holds what every driver shares: it is in
dry-run unless told otherwise, and in dry-run every SDK call it would make is recorded in
``log`` instead (one place: ``Device.send``); ``with device:`` connects it and stops it again,
whatever happens inside."""

from __future__ import annotations

from typing import Protocol

import numpy as np


class Hand(Protocol):
    joint_names: list[str]

    def connect(self) -> None: ...
    def command(self, q: np.ndarray) -> None:
        """Joint position targets (radians, the config's actuated order)."""

    def read(self) -> np.ndarray | None:
        """Measured joint positions (radians), or None when the device reports none."""

    def stop(self) -> None:
        """Hold still / release torque; must be safe to call at any time, repeatedly."""


class Arm(Protocol):
    def connect(self) -> None: ...
    def move_to(self, T_base_tool: np.ndarray) -> None:
        """Servo the tool (robot hand) frame to a 4 x 4 pose in the arm's base frame, metres."""

    def stop(self) -> None: ...


class Camera(Protocol):
    def connect(self) -> None: ...
    def capture(self) -> dict:
        """One frame: ``rgb`` (H, W, 3) uint8, ``depth`` (H, W) float32 metres, ``K`` (3, 3),
        ``T_world_camera`` (4, 4) — what ``hug predict`` reads once saved by ``save_frame``."""
        ...

    def stop(self) -> None: ...


class DryRunLog:
    """What a dry-run device would have sent, in order: (method, payload) pairs."""

    def __init__(self) -> None:
        self.sent: list[tuple[str, object]] = []

    def record(self, method: str, payload: object) -> None:
        self.sent.append((method, payload))


class Device:
    """A driver's common part. Subclasses open their SDK object in ``open_sdk`` (only when live)
    and talk to it through ``send``, never directly."""

    def __init__(self, sdk: object | None = None, dry_run: bool = True) -> None:
        self.sdk, self.dry_run = sdk, dry_run  # sdk: an injected SDK object (tests), else opened
        self.log = DryRunLog()

    def open_sdk(self) -> object:
        """The live SDK object (a serial port, an API client); an ``InputError`` when it cannot
        be opened or is not installed."""
        raise NotImplementedError

    def connect(self) -> None:
        if self.dry_run:
            return
        if self.sdk is None:
            self.sdk = self.open_sdk()
        self.on_connect()

    def on_connect(self) -> None:
        """What to send once connected (enable motors, set modes); through ``send``."""

    def send(self, method: str, *args: object, **kwargs: object) -> object:
        """Call ``sdk.method(*args, **kwargs)``, or in dry-run record it (the first argument as the
        payload) and return None."""
        if self.dry_run:
            self.log.record(method, args[0] if len(args) == 1 else args)
            return None
        return getattr(self.sdk, method)(*args, **kwargs)

    def stop(self) -> None:
        """Safe at any time and repeatedly (before connecting it does nothing)."""

    def __enter__(self):
        self.connect()
        return self

    def __exit__(self, *exc: object) -> bool:
        self.stop()
        return False
