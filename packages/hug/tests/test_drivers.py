"""Drivers with fake transports: the Ability serial frame byte for byte, a fake xArm API, the
WUJI array layout, dry-run never sending, and the safety layer (limits, watchdog, stop on error)."""

from __future__ import annotations

import struct
import time

import numpy as np
import pytest

from hug_grasp.drivers.ability import (
    FRAME_ORDER,
    AbilitySerialHand,
    parse_reply,
    position_frame,
    read_frame,
    stuff,
    unstuff,
)
from hug_grasp.drivers.safety import Limits, Safety
from hug_grasp.drivers.wuji import WujiHand
from hug_grasp.drivers.xarm import XArm
from hug_grasp.errors import DeviceError, InputError
from hug_grasp.robots.config import load_robot_hand

# A variant-0 reply as the hand sends it before stuffing (built from PSYONIC's published layout,
# not captured from a hand): positions 10, 20, 30, 45, 60, -30 deg; currents 0.1 .. 0.5, -0.6 A;
# touch sensor k reads 137 k mod 4096; status 0.
REPLY_V0 = bytes.fromhex(
    "1088083e0011117c009919ba006626f8003333360167e68cfe00900812b11924d22a36f33b48144d5a355e6c566f"
    "7e7780909891a2b9a2b4dab3c6fbc4d81cd6ea3de7fc5ef80046"
)
# Variant 2: the same positions and currents, velocities 100, -200, 300, 0, 50, -1000 deg/s, status 3.
REPLY_V2 = bytes.fromhex("1288083e0011117c009919ba006626f8003333360167e68cfe440478f7cd0c0000220256d5033c")


def reply_v0(positions_deg, currents_a) -> bytes:
    """A variant-0 reply frame (unstuffed) with these positions and currents, no touch."""
    pairs = zip(positions_deg, currents_a, strict=True)
    values = [v for p, c in pairs for v in (round(p * 32767 / 150), round(c * 620.606))]
    body = bytes([0x10]) + struct.pack("<12h", *values) + bytes(45) + bytes([0])
    return body + bytes([(-sum(body)) & 0xFF])


def sent_deg(port) -> np.ndarray:
    """The angles (FRAME_ORDER, degrees) of the last command written to ``port``."""
    return np.array(struct.unpack("<6h", unstuff(port.written[-1])[2:14])) * 150 / 32767


class FakeSerial:
    """A serial port in front of a hand that answers each command with a variant-0 reply: it
    reaches the commanded angles, except fingers in ``stall_deg`` (FRAME_ORDER index -> angle),
    which stop there and draw ``stall_a``."""

    def __init__(self, stall_deg: dict[int, float] | None = None, stall_a: float = 1.2) -> None:
        self.written: list[bytes] = []
        self.pending = bytearray()
        self.stall_deg, self.stall_a = stall_deg or {}, stall_a

    def write(self, data: bytes) -> int:
        self.written.append(data)
        commanded = np.array(struct.unpack("<6h", unstuff(data)[2:14])) * 150 / 32767
        positions, currents = commanded.copy(), np.full(6, 0.05)
        for k, angle in self.stall_deg.items():
            if commanded[k] >= angle:
                positions[k], currents[k] = angle, self.stall_a
        self.pending += b"\x00" + stuff(reply_v0(positions, currents))  # a stray byte first
        return len(data)

    def read(self, n: int) -> bytes:
        out, self.pending = bytes(self.pending[:n]), self.pending[n:]
        return out


class FakeXArmAPI:
    connected = True

    def __init__(self) -> None:
        self.calls: list[tuple] = []

    def __getattr__(self, name):
        def call(*args, **kwargs):
            self.calls.append((name, args, kwargs))
            return 0

        return call


def test_ability_position_frame_layout() -> None:
    degrees = np.array([10.0, 20.0, 30.0, 45.0, 60.0, -30.0])
    frame = position_frame(degrees, reply_mode=1)
    assert frame[0] == 0x50
    assert frame[1] == 0x11
    assert len(frame) == 2 + 12 + 1
    values = struct.unpack("<6h", frame[2:14])
    assert list(values) == [round(d * 32767 / 150) for d in degrees]
    assert sum(frame) & 0xFF == 0  # the checksum byte makes the byte sum vanish
    # Out-of-range angles are clamped: fingers 0..100 deg, the rotator -100..0 deg.
    clamped = struct.unpack("<6h", position_frame(np.array([150.0, -5, 0, 0, 0, 20.0]))[2:14])
    assert clamped[0] == round(100 * 32767 / 150)
    assert clamped[1] == 0
    assert clamped[5] == 0


def test_byte_stuffing_round_trip() -> None:
    raw = bytes([0x50, 0x7E, 0x01, 0x7D, 0x20])
    stuffed = stuff(raw)
    assert stuffed[0] == stuffed[-1] == 0x7E
    assert 0x7E not in stuffed[1:-1]
    assert stuffed[1:-1] == bytes([0x50, 0x7D, 0x5E, 0x01, 0x7D, 0x5D, 0x20])
    assert unstuff(stuffed) == raw


def test_ability_hand_dry_run_never_sends() -> None:
    joints = load_robot_hand("ability").joints
    q = np.radians([-20.0, 30, 40, 50, 60, 70])  # config order: thumb_q1, thumb_q2, index..pinky
    port = FakeSerial()
    dry = AbilitySerialHand(joints, transport=port)  # dry-run is the default
    dry.connect()
    dry.command(q)
    assert port.written == []
    assert len(dry.log.sent) == 1
    live = AbilitySerialHand(joints, transport=port, dry_run=False)
    live.command(q)
    values = struct.unpack("<6h", unstuff(port.written[0])[2:14])
    expected = [np.degrees(q[joints.index(name)]) for name in FRAME_ORDER]  # index .. thumb rotator
    assert list(values) == [round(d * 32767 / 150) for d in expected]


def test_ability_replies_parse_to_known_values() -> None:
    v0 = parse_reply(REPLY_V0)
    assert v0.variant == 0
    assert v0.status == 0
    assert v0.velocities_deg_s is None
    assert v0.positions_deg == pytest.approx([10, 20, 30, 45, 60, -30], abs=150 / 32767)
    assert v0.currents_a == pytest.approx([0.1, 0.2, 0.3, 0.4, 0.5, -0.6], abs=1 / 620)
    assert v0.touch.tolist() == [137 * k % 4096 for k in range(30)]
    v2 = parse_reply(REPLY_V2)
    assert v2.variant == 2
    assert v2.status == 3
    assert v2.touch is None
    assert v2.velocities_deg_s == pytest.approx([100, -200, 300, 0, 50, -1000], abs=3000 / 32767)
    assert v2.currents_a == pytest.approx(v0.currents_a)
    # Through the wire: stuffed (the touch bytes hold 0x7E and 0x7D), after a stray byte.
    assert b"\x7e" in REPLY_V0[1:-1]

    class Port:
        data = bytearray(b"\x12\x7e" + stuff(REPLY_V0))

        def read(self, n):
            out, self.data[:] = bytes(self.data[:n]), self.data[n:]
            return out

    assert read_frame(Port()) == REPLY_V0


@pytest.mark.parametrize(
    ("frame", "message"),
    [
        (REPLY_V0[:-5], "variant 0 has 67 bytes, expected 72"),
        (REPLY_V0[:-1] + bytes([REPLY_V0[-1] ^ 0x01]), "checksum"),
        (bytes([0x1F]) + REPLY_V0[1:], "names no reply variant"),
        (b"", "empty reply"),
    ],
)
def test_ability_replies_that_do_not_parse_say_why(frame: bytes, message: str) -> None:
    with pytest.raises(DeviceError, match=message):
        parse_reply(frame)


def test_ability_closes_the_loop_and_limits_the_squeeze() -> None:
    """Live commands read the reply back: ``read`` gives the measured angles in config order;
    a finger that stalls on the object at more than max_effort is held where it stopped."""
    joints = load_robot_hand("ability").joints
    index = FRAME_ORDER.index("index_q1")
    port = FakeSerial(stall_deg={index: 40.0}, stall_a=1.2)
    hand = AbilitySerialHand(joints, transport=port, dry_run=False, max_effort_a=1.0)
    q = np.zeros(len(joints))
    for degrees in (30.0, 45.0, 60.0, 70.0):  # closing the index finger onto an object at 40 deg
        q[joints.index("index_q1")] = np.radians(degrees)
        hand.command(q)
        measured = hand.read()
        assert np.degrees(measured[joints.index("index_q1")]) == pytest.approx(min(degrees, 40.0), abs=0.01)
    assert sent_deg(port)[index] == pytest.approx(40.0, abs=0.01)  # held at the contact, not pushed to 70
    assert hand.last_reply.currents_a[index] == pytest.approx(1.2, abs=0.01)
    q[joints.index("index_q1")] = np.radians(20.0)  # opening is always allowed
    hand.command(q)
    assert sent_deg(port)[index] == pytest.approx(20.0, abs=0.01)
    unlimited = AbilitySerialHand(joints, transport=FakeSerial(stall_deg={index: 40.0}), dry_run=False)
    for degrees in (30.0, 45.0, 60.0):
        q[joints.index("index_q1")] = np.radians(degrees)
        unlimited.command(q)
    assert sent_deg(unlimited.sdk)[index] == pytest.approx(60.0, abs=0.01)
    with pytest.raises(InputError, match="max_effort"):
        AbilitySerialHand(joints, max_effort_a=-1.0)


def test_a_reply_that_does_not_parse_stops_every_device() -> None:
    from hug_grasp.execution.plan import plan_grasp
    from hug_grasp.execution.run import execute
    from hug_grasp.io.robot_grasps import RobotGrasps

    config = load_robot_hand("ability")

    class Garbled(FakeSerial):
        def write(self, data: bytes) -> int:
            self.written.append(data)
            if len(self.written) == 3:  # the third reply loses a byte on the wire
                self.pending += stuff(reply_v0(np.zeros(6), np.zeros(6))[:-2] + b"\x00")
            else:
                self.pending += stuff(reply_v0(np.zeros(6), np.zeros(6)))
            return len(data)

    grasps = RobotGrasps(
        robot=config.name,
        joint_names=config.joints,
        q=((config.lower + config.upper) / 2)[None],
        q_pregrasp=config.open[None],
        T_robot=np.eye(4)[None],
        T_pregrasp=np.eye(4)[None],
        tip_error_m=np.zeros((1, len(config.tip_links))),
        reachable=np.ones(1, bool),
        frame="world",
    )
    plan = plan_grasp(grasps, 0, config)
    hand = AbilitySerialHand(config.joints, transport=Garbled(), dry_run=False)
    other = Recorder()
    safety = Safety(Limits(config.lower, config.upper, max_joint_step=1.0), [hand, other], heartbeat_s=5.0)
    with pytest.raises(DeviceError, match="variant 0 has 71 bytes"):
        execute(plan, hand, None, safety, np.eye(4), realtime=False)
    assert safety.stopped
    assert other.stops == 1
    assert "variant 0 has 71 bytes" in safety.stopped_reason
    # nothing sent after
    assert "\n" not in safety.stopped_reason
    assert len(hand.sdk.written) == 3


def test_xarm_with_a_fake_api() -> None:
    api = FakeXArmAPI()
    T = np.eye(4)
    T[:3, 3] = [0.3, -0.1, 0.25]
    dry = XArm(api=api)
    dry.connect()
    dry.move_to(T)
    assert api.calls == []
    assert dry.log.sent[0][1][:3] == pytest.approx([300.0, -100.0, 250.0])
    live = XArm(api=api, dry_run=False)
    live.connect()
    live.move_to(T)
    live.stop()
    names = [c[0] for c in api.calls]
    assert names == [
        "clean_error",
        "motion_enable",
        "set_mode",
        "set_state",
        "set_servo_cartesian",
        "set_state",
    ]
    # servo mode; stop state
    assert api.calls[2][1] == (1,)
    assert api.calls[-1][1] == (4,)
    assert api.calls[4][1][0][:3] == pytest.approx([300.0, -100.0, 250.0])
    api.connected = False
    with pytest.raises(InputError, match="cannot connect"):
        XArm(api=api, ip="10.0.0.9", dry_run=False).connect()


def test_wuji_rows_are_fingers() -> None:
    class FakeWuji:
        def __init__(self) -> None:
            self.targets = []

        def write_joint_enabled(self, on: bool) -> None:
            self.enabled = on

        def write_joint_target_position(self, x: np.ndarray) -> None:
            self.targets.append(x)

    device = FakeWuji()
    hand = WujiHand(load_robot_hand("wuji").joints, device=device, dry_run=False)
    hand.connect()
    assert not hasattr(device, "effort_limit")  # no max_effort: the hand keeps its own limit
    hand.command(np.arange(20) / 100)
    # index J1
    assert device.targets[0].shape == (5, 4)
    assert device.targets[0][1, 0] == pytest.approx(0.04)
    hand.stop()
    assert device.enabled is False
    with pytest.raises(InputError, match="20 joints"):
        WujiHand(["a", "b"])


def test_wuji_applies_max_effort_before_enabling() -> None:
    calls = []

    class FakeWuji:
        def __getattr__(self, name):
            return lambda *args: calls.append((name, args))

    joints = load_robot_hand("wuji").joints
    WujiHand(joints, device=FakeWuji(), dry_run=False, max_effort_a=0.8).connect()
    assert calls == [("write_joint_effort_limit", (0.8,)), ("write_joint_enabled", (True,))]
    with pytest.raises(InputError, match=r"\(0, 3.5\] A"):
        WujiHand(joints, max_effort_a=5.0)


class Recorder:
    def __init__(self) -> None:
        self.stops = 0

    def stop(self) -> None:
        self.stops += 1


def test_safety_clamps_to_joint_velocity_and_workspace_limits() -> None:
    limits = Limits(
        np.zeros(2),
        np.ones(2),
        max_joint_step=0.1,
        workspace_min=np.array([-0.5, -0.5, 0.0]),
        workspace_max=np.array([0.5, 0.5, 0.8]),
        max_linear_step=0.05,
    )
    safety = Safety(limits, [])
    assert safety.joints([2.0, -1.0]).tolist() == [1.0, 0.0]  # the first command: limits only
    assert safety.joints([0.0, 1.0]).tolist() == pytest.approx([0.9, 0.1])  # then at most 0.1 rad
    T = np.eye(4)
    T[:3, 3] = [0.9, 0.0, -0.3]
    assert safety.pose(T)[:3, 3].tolist() == [0.5, 0.0, 0.0]
    T[:3, 3] = [0.5, 0.3, 0.0]
    assert safety.pose(T)[:3, 3].tolist() == pytest.approx([0.5, 0.05, 0.0])


def test_missed_heartbeat_and_exceptions_stop_the_devices() -> None:
    device = Recorder()
    safety = Safety(Limits(np.zeros(1), np.ones(1)), [device], heartbeat_s=0.1)
    with safety.guard():
        time.sleep(0.4)  # the loop stalls: no heartbeat
    assert safety.stopped
    assert "missed heartbeat" in safety.stopped_reason
    assert device.stops >= 1
    device = Recorder()
    safety = Safety(Limits(np.zeros(1), np.ones(1)), [device], heartbeat_s=5.0)
    with pytest.raises(RuntimeError), safety.guard():
        raise RuntimeError("encoder fault")
    assert device.stops == 1
    assert safety.stopped_reason == "RuntimeError: encoder fault"
    device = Recorder()
    safety = Safety(Limits(np.zeros(1), np.ones(1)), [device], heartbeat_s=5.0)
    with safety.guard():
        safety.heartbeat()
    assert not safety.stopped
    assert device.stops == 0


def test_cameras_write_frames_that_predict_reads(tmp_path) -> None:
    from hug_grasp.drivers.cameras import FrameFileCamera, save_frame
    from hug_grasp.io.rgbd_frame import read_rgbd_frame

    rng = np.random.default_rng(0)
    frame = {
        "rgb": rng.integers(0, 255, (48, 64, 3), dtype=np.uint8),
        "depth": np.full((48, 64), 0.7, np.float32),
        "K": np.array([[60.0, 0, 31.5], [0, 60.0, 23.5], [0, 0, 1]]),
        "T_world_camera": np.eye(4),
    }
    path = save_frame(tmp_path / "capture.npz", frame)
    read = read_rgbd_frame(path)
    assert np.array_equal(read.rgb, frame["rgb"])
    assert np.allclose(read.depth, 0.7)
    assert np.allclose(read.K, frame["K"])
    camera = FrameFileCamera([path, path])
    camera.connect()
    assert np.array_equal(camera.capture()["rgb"], frame["rgb"])
    with pytest.raises(InputError, match="not found"):
        FrameFileCamera([tmp_path / "missing.npz"]).connect()


def test_sdks_that_are_absent_fail_in_one_line() -> None:
    from hug_grasp.drivers.nero import NeroArm

    try:
        import pyAgxArm  # noqa: F401
    except ImportError:
        with pytest.raises(InputError, match="needs pyAgxArm"):
            NeroArm(dry_run=False).connect()
    NeroArm().connect()  # dry-run needs no SDK


def test_every_driver_is_a_device_that_never_calls_its_sdk_in_dry_run() -> None:
    """One dry-run path for all (``Device.send``): with an SDK object given but dry-run on,
    connecting, commanding and stopping record calls and make none; ``with`` stops on exit."""
    from hug_grasp.drivers.interfaces import Device
    from hug_grasp.drivers.nero import NeroArm

    wuji = load_robot_hand("wuji").joints
    ability = load_robot_hand("ability").joints
    T = np.eye(4)
    for make, act in (
        (lambda sdk: AbilitySerialHand(ability, transport=sdk), lambda d: d.command(np.zeros(len(ability)))),
        (lambda sdk: WujiHand(wuji, device=sdk), lambda d: d.command(np.zeros(20))),
        (lambda sdk: XArm(api=sdk), lambda d: d.move_to(T)),
        (lambda sdk: NeroArm(robot=sdk), lambda d: d.move_to(T)),
    ):
        sdk = FakeXArmAPI()
        device = make(sdk)
        assert isinstance(device, Device)
        assert device.dry_run
        with device as d:
            act(d)
        assert sdk.calls == [], type(device).__name__
        assert len(device.log.sent) >= 1, type(device).__name__
    live = XArm(api=FakeXArmAPI(), dry_run=False)
    with live:
        live.move_to(T)
    assert [c[0] for c in live.sdk.calls][-2:] == ["set_servo_cartesian", "set_state"]  # stopped on exit
