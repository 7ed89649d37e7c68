"""PSYONIC Ability hand over its serial protocol (PSYONIC's published serial API).

Position command frame, before byte stuffing:
``[0x50 address][0x10 + reply_mode][6 x int16 little-endian][checksum]``, values in the order
index, middle, ring, pinky, thumb flexor, thumb rotator, as degrees × 32767 / 150; checksum =
the negated byte sum & 0xFF. Stuffing wraps the frame in 0x7E and escapes 0x7E / 0x7D as
0x7D, byte ^ 0x20. Fingers take 0–100°, the rotator 0 to −100°; the hand wants a command at
least every 300 ms. The transport is anything with ``write(bytes)`` (pyserial's ``Serial``).
"""

from __future__ import annotations

import struct

import numpy as np

from hug_grasp.drivers.interfaces import Device
from hug_grasp.errors import InputError

ADDRESS = 0x50
POSITION = 0x10
SCALE = 32767 / 150  # int16 per degree
FRAME_ORDER = ("index_q1", "middle_q1", "ring_q1", "pinky_q1", "thumb_q2", "thumb_q1")
RANGE_DEG = [(0, 100)] * 5 + [(-100, 0)]


def stuff(frame: bytes) -> bytes:
    out = bytearray([0x7E])
    for byte in frame:
        out += bytes([0x7D, byte ^ 0x20]) if byte in (0x7E, 0x7D) else bytes([byte])
    return bytes(out + b"\x7e")


def unstuff(data: bytes) -> bytes:
    if len(data) < 2 or data[0] != 0x7E or data[-1] != 0x7E:
        raise ValueError("not a stuffed frame")
    out, escape = bytearray(), False
    for byte in data[1:-1]:
        if escape:
            out.append(byte ^ 0x20)
            escape = False
        elif byte == 0x7D:
            escape = True
        else:
            out.append(byte)
    return bytes(out)


def position_frame(degrees: np.ndarray, reply_mode: int = 0) -> bytes:
    """The unstuffed frame of six angles (degrees, FRAME_ORDER), clamped to the hand's ranges."""
    values = [
        int(np.clip(round(float(d) * SCALE), -32767, 32767))
        for d in (np.clip(d, lo, hi) for d, (lo, hi) in zip(degrees, RANGE_DEG, strict=True))
    ]
    body = bytes([ADDRESS, POSITION + reply_mode]) + struct.pack("<6h", *values)
    return body + bytes([(-sum(body)) & 0xFF])


class AbilitySerialHand(Device):
    """The Ability hand as a ``Hand``: radians in the config's actuated order, dry-run by default.
    The SDK object is the serial transport (anything with ``write(bytes)``)."""

    def __init__(
        self,
        joint_names: list[str],
        transport=None,
        port: str | None = None,
        baud: int = 460800,
        dry_run: bool = True,
    ) -> None:
        missing = [j for j in FRAME_ORDER if j not in joint_names]
        if missing:
            raise InputError(f"ability_serial: the config lacks joint {missing[0]!r}")
        super().__init__(transport, dry_run)
        self.joint_names = joint_names
        self.order = [joint_names.index(j) for j in FRAME_ORDER]
        self.port, self.baud = port, baud

    def open_sdk(self):
        if not self.port:
            raise InputError("ability_serial: --port is required to talk to the hand (e.g. /dev/ttyUSB0)")
        try:
            import serial
        except ImportError:
            raise InputError("ability_serial: needs pyserial (pip install 'hug-grasp[ability]')") from None
        try:
            return serial.Serial(self.port, self.baud, timeout=0.05)
        except (serial.SerialException, ValueError) as exc:
            raise InputError(f"ability_serial: cannot open {self.port!r} ({exc})") from None

    def command(self, q: np.ndarray) -> None:
        self.send("write", stuff(position_frame(np.degrees(np.asarray(q)[self.order]))))

    def read(self) -> np.ndarray | None:
        return None  # replies are not parsed: the position loop is open

    def stop(self) -> None:
        """Hold the current targets: the hand keeps its last position command."""
