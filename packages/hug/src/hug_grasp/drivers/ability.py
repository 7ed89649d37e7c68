"""PSYONIC Ability hand over its serial protocol (PSYONIC's published serial API).

Position command frame, before byte stuffing:
``[0x50 address][0x10 + reply_mode][6 x int16 little-endian][checksum]``, values in the order
index, middle, ring, pinky, thumb flexor, thumb rotator, as degrees × 32767 / 150; checksum =
the negated byte sum & 0xFF. Stuffing wraps the frame in 0x7E and escapes 0x7E / 0x7D as
0x7D, byte ^ 0x20. Fingers take 0–100°, the rotator 0 to −100°; the hand wants a command at
least every 300 ms.

Every command is answered by one stuffed reply frame, ``[header][payload][checksum]``, whose
header's low nibble is the reply variant the command asked for:

====  ==============================================================  =====
mode  payload (little-endian)                                          bytes
====  ==============================================================  =====
0     6 × (int16 position, int16 current), 30 touch sensors packed     72
      as 12-bit pairs in 45 bytes, one status byte
1     the same with rotor velocity in place of current                 72
2     6 × (int16 position, int16 current), 6 × int16 velocity, status  39
====  ==============================================================  =====

(bytes: the whole unstuffed reply, header and checksum included). Positions use the command's
scale; current is A × 620.606; velocity is deg/s × 32767 / 3000; a non-zero status byte means
the hand detected a collision or a hot motor. The transport is anything with ``write(bytes)``
and ``read(n)`` (pyserial's ``Serial``).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

import numpy as np

from hug_grasp.drivers.interfaces import Device
from hug_grasp.errors import DeviceError, InputError

ADDRESS = 0x50
POSITION = 0x10
SCALE = 32767 / 150  # int16 per degree
FRAME_ORDER = ("index_q1", "middle_q1", "ring_q1", "pinky_q1", "thumb_q2", "thumb_q1")
RANGE_DEG = [(0, 100)] * 5 + [(-100, 0)]
CURRENT_SCALE = 620.606  # int16 per ampere
VELOCITY_SCALE = 32767 / 3000  # int16 per degree per second
REPLY_BYTES = {0: 72, 1: 72, 2: 39}  # reply variant -> unstuffed length, header and checksum included
MAX_REPLY_BYTES = 2 * max(REPLY_BYTES.values()) + 2  # a stuffed reply is never longer


def stuff(frame: bytes) -> bytes:
    out = bytearray([0x7E])
    for byte in frame:
        out += bytes([0x7D, byte ^ 0x20]) if byte in (0x7E, 0x7D) else bytes([byte])
    return bytes(out + b"\x7e")


def unstuff(data: bytes) -> bytes:
    if len(data) < 2 or data[0] != 0x7E or data[-1] != 0x7E:
        raise DeviceError("ability_serial: reply is not a 0x7E-delimited frame")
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


@dataclass(frozen=True)
class Reply:
    """One parsed reply, values in FRAME_ORDER (index .. thumb rotator)."""

    variant: int
    positions_deg: np.ndarray  # (6,)
    currents_a: np.ndarray | None  # (6,), variants 0 and 2
    velocities_deg_s: np.ndarray | None  # (6,), variants 1 and 2
    touch: np.ndarray | None  # (30,) raw 12-bit sensor values, variants 0 and 1
    status: int  # non-zero: collision or hot motor


def _touch(packed: bytes) -> np.ndarray:
    """30 12-bit values from 45 bytes: each 3 bytes hold two, low nibble first."""
    b0, b1, b2 = np.frombuffer(packed, np.uint8).astype(np.int32).reshape(15, 3).T
    return np.stack([b0 | (b1 & 0x0F) << 8, b1 >> 4 | b2 << 4], axis=1).reshape(30)


def parse_reply(frame: bytes) -> Reply:
    """An unstuffed reply frame; a ``DeviceError`` naming what is wrong when it does not parse."""
    if not frame:
        raise DeviceError("ability_serial: empty reply frame")
    variant = frame[0] & 0x0F
    expected = REPLY_BYTES.get(variant)
    if expected is None:
        raise DeviceError(f"ability_serial: reply header 0x{frame[0]:02x} names no reply variant (0, 1 or 2)")
    if len(frame) != expected:
        raise DeviceError(
            f"ability_serial: reply variant {variant} has {len(frame)} bytes, expected {expected}"
        )
    if sum(frame) & 0xFF:
        raise DeviceError(f"ability_serial: reply checksum 0x{frame[-1]:02x} does not match its bytes")
    pairs = np.array(struct.unpack("<12h", frame[1:25]), np.float64).reshape(6, 2)
    positions = pairs[:, 0] / SCALE
    if variant == 2:
        velocities = np.array(struct.unpack("<6h", frame[25:37]), np.float64) / VELOCITY_SCALE
        return Reply(variant, positions, pairs[:, 1] / CURRENT_SCALE, velocities, None, frame[37])
    second = pairs[:, 1] / (CURRENT_SCALE if variant == 0 else VELOCITY_SCALE)
    currents, velocities = (second, None) if variant == 0 else (None, second)
    return Reply(variant, positions, currents, velocities, _touch(frame[25:70]), frame[70])


def read_frame(transport, max_bytes: int = MAX_REPLY_BYTES) -> bytes:
    """The next stuffed frame from the transport (``read(1)`` returns b"" on its timeout), unstuffed."""
    data = bytearray()
    while len(data) < max_bytes:
        byte = transport.read(1)
        if not byte:
            raise DeviceError("ability_serial: no reply from the hand within the serial timeout")
        if not data and byte != b"\x7e":
            continue  # the tail of an earlier frame: wait for a start
        if byte == b"\x7e" and len(data) == 1:
            continue  # two delimiters in a row: the second starts the frame
        data += byte
        if byte == b"\x7e" and len(data) > 1:
            return unstuff(bytes(data))
    raise DeviceError(f"ability_serial: no frame end within {max_bytes} bytes")


class AbilitySerialHand(Device):
    """The Ability hand as a ``Hand``: radians in the config's actuated order, dry-run by default.
    The SDK object is the serial transport (``write(bytes)``, ``read(n)``).

    Live, every command asks for reply variant ``reply_mode`` and reads it back: ``read()`` gives
    the measured positions (the position loop is closed by the caller), ``last_reply`` the
    currents and touch sensors. With ``max_effort_a`` (``force_close.max_effort``, amperes), a
    finger whose measured current reached the limit is not driven further in the direction it
    pushes (the sign of its current): its target is held at its measured position until the
    command backs off, so the squeeze settles near that current."""

    def __init__(
        self,
        joint_names: list[str],
        *,
        transport=None,
        port: str | None = None,
        baud: int = 460800,
        dry_run: bool = True,
        reply_mode: int = 0,
        max_effort_a: float | None = None,
    ) -> None:
        missing = [j for j in FRAME_ORDER if j not in joint_names]
        if missing:
            raise InputError(f"ability_serial: the config lacks joint {missing[0]!r}")
        if reply_mode not in REPLY_BYTES:
            raise InputError(f"ability_serial: reply_mode: expected 0, 1 or 2, got {reply_mode!r}")
        if max_effort_a is not None and not max_effort_a > 0:
            raise InputError(f"force_close.max_effort: expected a current > 0 A, got {max_effort_a!r}")
        super().__init__(transport, dry_run)
        self.joint_names = joint_names
        self.order = [joint_names.index(j) for j in FRAME_ORDER]
        self.port, self.baud = port, baud
        self.reply_mode, self.max_effort_a = reply_mode, max_effort_a
        self.last_reply: Reply | None = None

    def open_sdk(self):
        if not self.port:
            raise InputError(
                "port: required to talk to the Ability hand over serial (e.g. /dev/ttyUSB0)", param="port"
            )
        try:
            import serial
        except ImportError:
            raise InputError("ability_serial: needs pyserial (pip install 'hug-grasp[ability]')") from None
        try:
            return serial.Serial(self.port, self.baud, timeout=0.05)
        except (serial.SerialException, ValueError) as exc:
            raise InputError(f"ability_serial: cannot open {self.port!r} ({exc})") from None

    def _limit_effort(self, degrees: np.ndarray) -> np.ndarray:
        """Hold each finger at its measured position once its current reached ``max_effort_a``
        while the new target asks for more in the direction the motor already pushes (the sign
        of its current)."""
        reply = self.last_reply
        if self.max_effort_a is None or reply is None or reply.currents_a is None:
            return degrees
        current = reply.currents_a
        pushing = np.sign(degrees - reply.positions_deg) == np.sign(current)
        held = (np.abs(current) >= self.max_effort_a) & pushing
        return np.where(held, reply.positions_deg, degrees)

    def command(self, q: np.ndarray) -> None:
        degrees = self._limit_effort(np.degrees(np.asarray(q, np.float64)[self.order]))
        self.send("write", stuff(position_frame(degrees, self.reply_mode)))
        if not self.dry_run:
            self.last_reply = parse_reply(read_frame(self.sdk))

    def read(self) -> np.ndarray | None:
        """Measured joint positions (radians, the config's order) from the last reply; None in
        dry-run or before the first command. Joints the hand does not report keep NaN."""
        if self.last_reply is None:
            return None
        q = np.full(len(self.joint_names), np.nan)
        q[self.order] = np.radians(self.last_reply.positions_deg)
        return q

    def stop(self) -> None:
        """Hold the current targets: the hand keeps its last position command."""
