"""Safety around the devices: limits on every command, a heartbeat watchdog, stop on error."""

from __future__ import annotations

import contextlib
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from hug_grasp.drivers.interfaces import Arm, Hand


@dataclass(frozen=True)
class Limits:
    lower: np.ndarray  # joint limits, radians
    upper: np.ndarray
    max_joint_step: float = 0.05  # radians per command (velocity limit x command period)
    workspace_min: np.ndarray | None = None  # (3,) metres, arm base frame
    workspace_max: np.ndarray | None = None
    max_linear_step: float = 0.01  # metres per command


class Safety:
    """Clamp commands, watch the heartbeat, stop the devices on anything unexpected."""

    def __init__(self, limits: Limits, devices: list[Hand | Arm], heartbeat_s: float = 0.5) -> None:
        self.limits, self.devices, self.heartbeat_s = limits, devices, heartbeat_s
        self._last_q: np.ndarray | None = None
        self._last_p: np.ndarray | None = None
        self._beat = time.monotonic()
        self._stop = threading.Event()  # the devices were stopped
        self._done = threading.Event()  # the guarded loop ended
        self.stopped_reason: str | None = None
        self._watchdog: threading.Thread | None = None

    def joints(self, q: np.ndarray) -> np.ndarray:
        """q within the joint limits and at most ``max_joint_step`` from the last command."""
        q = np.clip(np.asarray(q, np.float64), self.limits.lower, self.limits.upper)
        if self._last_q is not None:
            step = self.limits.max_joint_step
            q = np.clip(q, self._last_q - step, self._last_q + step)
        self._last_q = q
        return q

    def pose(self, T: np.ndarray) -> np.ndarray:
        """The pose with its position inside the workspace box and near the last command."""
        T = np.array(T, np.float64)
        if self.limits.workspace_min is not None:
            T[:3, 3] = np.clip(T[:3, 3], self.limits.workspace_min, self.limits.workspace_max)
        if self._last_p is not None:
            delta = T[:3, 3] - self._last_p
            norm = np.linalg.norm(delta)
            if norm > self.limits.max_linear_step:
                T[:3, 3] = self._last_p + delta * self.limits.max_linear_step / norm
        self._last_p = T[:3, 3].copy()
        return T

    def heartbeat(self) -> None:
        self._beat = time.monotonic()

    def stop_all(self, reason: str) -> None:
        if self.stopped_reason is None:
            self.stopped_reason = reason
        self._stop.set()
        for device in self.devices:
            with contextlib.suppress(Exception):  # one failing stop must not keep the others moving
                device.stop()

    @property
    def stopped(self) -> bool:
        return self._stop.is_set()

    def _watch(self) -> None:
        while not self._done.wait(self.heartbeat_s / 4):
            if not self.stopped and time.monotonic() - self._beat > self.heartbeat_s:
                self.stop_all(f"missed heartbeat ({self.heartbeat_s:.2f} s)")

    @contextlib.contextmanager
    def guard(self) -> Iterator[Safety]:
        """Run the control loop inside: the watchdog runs, and any exception stops the devices."""
        self.heartbeat()
        self._watchdog = threading.Thread(target=self._watch, daemon=True)
        self._watchdog.start()
        try:
            yield self
        except BaseException as exc:
            self.stop_all(f"{type(exc).__name__}: {exc}")
            raise
        finally:
            self._done.set()
            self._watchdog.join(timeout=1.0)
