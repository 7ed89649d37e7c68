"""Drivers with fake transports: the Ability serial frame byte for byte, a fake xArm API, the
WUJI array layout, dry-run never sending, and the safety layer (limits, watchdog, stop on error)."""

from __future__ import annotations

import struct
import time

import numpy as np
import pytest

from hug_grasp.drivers.ability import FRAME_ORDER, AbilitySerialHand, position_frame, stuff, unstuff
from hug_grasp.drivers.safety import Limits, Safety
from hug_grasp.drivers.wuji import WujiHand
from hug_grasp.drivers.xarm import XArm
from hug_grasp.errors import InputError
from hug_grasp.robots.config import load_robot_hand


class FakeSerial:
    def __init__(self) -> None:
        self.written: list[bytes] = []

    def write(self, data: bytes) -> int:
        self.written.append(data)
        return len(data)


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
    assert frame[0] == 0x50 and frame[1] == 0x11 and len(frame) == 2 + 12 + 1
    values = struct.unpack("<6h", frame[2:14])
    assert list(values) == [round(d * 32767 / 150) for d in degrees]
    assert sum(frame) & 0xFF == 0  # the checksum byte makes the byte sum vanish
    # Out-of-range angles are clamped: fingers 0..100 deg, the rotator -100..0 deg.
    clamped = struct.unpack("<6h", position_frame(np.array([150.0, -5, 0, 0, 0, 20.0]))[2:14])
    assert clamped[0] == round(100 * 32767 / 150) and clamped[1] == 0 and clamped[5] == 0


def test_byte_stuffing_round_trip() -> None:
    raw = bytes([0x50, 0x7E, 0x01, 0x7D, 0x20])
    stuffed = stuff(raw)
    assert stuffed[0] == stuffed[-1] == 0x7E and 0x7E not in stuffed[1:-1]
    assert stuffed[1:-1] == bytes([0x50, 0x7D, 0x5E, 0x01, 0x7D, 0x5D, 0x20])
    assert unstuff(stuffed) == raw


def test_ability_hand_dry_run_never_sends() -> None:
    joints = load_robot_hand("ability").joints
    q = np.radians([-20.0, 30, 40, 50, 60, 70])  # config order: thumb_q1, thumb_q2, index..pinky
    port = FakeSerial()
    dry = AbilitySerialHand(joints, transport=port)  # dry-run is the default
    dry.connect()
    dry.command(q)
    assert port.written == [] and len(dry.log.sent) == 1
    live = AbilitySerialHand(joints, transport=port, dry_run=False)
    live.command(q)
    values = struct.unpack("<6h", unstuff(port.written[0])[2:14])
    expected = [np.degrees(q[joints.index(name)]) for name in FRAME_ORDER]  # index .. thumb rotator
    assert list(values) == [round(d * 32767 / 150) for d in expected]


def test_xarm_with_a_fake_api() -> None:
    api = FakeXArmAPI()
    T = np.eye(4)
    T[:3, 3] = [0.3, -0.1, 0.25]
    dry = XArm(api=api)
    dry.connect()
    dry.move_to(T)
    assert api.calls == [] and dry.log.sent[0][1][:3] == pytest.approx([300.0, -100.0, 250.0])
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
    assert api.calls[2][1] == (1,) and api.calls[-1][1] == (4,)  # servo mode; stop state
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
    hand.command(np.arange(20) / 100)
    assert device.targets[0].shape == (5, 4) and device.targets[0][1, 0] == pytest.approx(0.04)  # index J1
    hand.stop()
    assert device.enabled is False
    with pytest.raises(InputError, match="20 joints"):
        WujiHand(["a", "b"])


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
    assert safety.stopped and "missed heartbeat" in safety.stopped_reason and device.stops >= 1
    device = Recorder()
    safety = Safety(Limits(np.zeros(1), np.ones(1)), [device], heartbeat_s=5.0)
    with pytest.raises(RuntimeError), safety.guard():
        raise RuntimeError("encoder fault")
    assert device.stops == 1 and safety.stopped_reason == "RuntimeError: encoder fault"
    device = Recorder()
    safety = Safety(Limits(np.zeros(1), np.ones(1)), [device], heartbeat_s=5.0)
    with safety.guard():
        safety.heartbeat()
    assert not safety.stopped and device.stops == 0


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
    assert (
        np.array_equal(read.rgb, frame["rgb"])
        and np.allclose(read.depth, 0.7)
        and np.allclose(read.K, frame["K"])
    )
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
        assert isinstance(device, Device) and device.dry_run
        with device as d:
            act(d)
        assert sdk.calls == [] and len(device.log.sent) >= 1, type(device).__name__
    live = XArm(api=FakeXArmAPI(), dry_run=False)
    with live:
        live.move_to(T)
    assert [c[0] for c in live.sdk.calls][-2:] == ["set_servo_cartesian", "set_state"]  # stopped on exit
