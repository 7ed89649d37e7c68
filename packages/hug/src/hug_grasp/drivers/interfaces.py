"""The three device interfaces the execution loop talks to (LeRobot-style: small and explicit)."""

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

    def stop(self) -> None: ...


class DryRunLog:
    """What a dry-run device would have sent, in order: (method, payload) pairs."""

    def __init__(self) -> None:
        self.sent: list[tuple[str, object]] = []

    def record(self, method: str, payload: object) -> None:
        self.sent.append((method, payload))
