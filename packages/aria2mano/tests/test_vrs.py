"""aria2mano extract on the real Aria Gen 2 recording, checked against projectaria-tools."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from aria2mano.io.recording import read_recording
from aria2mano.io.vrs import extract

GEN2 = (
    Path(__file__).parents[3]
    / "../shared/reference/aria/gen2/aria_gen2_unit_test_sequence_with_bluetooth.vrs"
)


@pytest.fixture(scope="module")
def extracted(tmp_path_factory: pytest.TempPathFactory):
    data_provider = pytest.importorskip("projectaria_tools.core.data_provider")
    if not GEN2.exists():
        pytest.skip("reference Gen 2 recording not available")
    out = extract(GEN2.resolve(), tmp_path_factory.mktemp("gen2") / "rec", progress=False)
    return read_recording(out), data_provider.create_vrs_data_provider(str(GEN2.resolve()))


def test_cameras_and_calibrations(extracted) -> None:
    rec, provider = extracted
    device = provider.get_device_calibration()
    assert rec.device == "aria_gen2"
    assert rec.stereo_pairs == [("slam-front-left", "slam-front-right")]
    for label, stream in rec.cameras.items():
        ref = device.get_camera_calib(label)
        assert np.allclose(stream.camera.params, ref.get_projection_params())
        assert (stream.camera.width, stream.camera.height) == tuple(ref.get_image_size())
        assert np.allclose(stream.camera.T_device_camera, ref.get_transform_device_camera().to_matrix())
        sid = provider.get_stream_id_from_label(label)
        assert len(stream.files) == provider.get_num_data(sid)
        image, record = provider.get_image_data_by_index(sid, 0)
        assert stream.timestamps_ns[0] == record.capture_timestamp_ns
        ours, theirs = stream.image(0).astype(float), image.to_numpy_array().astype(float)
        if stream.kind == "gray":
            assert np.array_equal(ours, theirs)  # PNG is lossless
        else:
            assert np.abs(ours - theirs).mean() < 3.0  # JPEG quality 95


def test_hand_tracking_and_trajectory(extracted) -> None:
    rec, provider = extracted
    hands = rec.hand_tracking()
    sid = provider.get_stream_id_from_label("handtracking")
    assert len(hands.t_ns) == provider.get_num_data(sid)
    for k in range(len(hands.t_ns)):
        ref = provider.get_hand_pose_data_by_index(sid, k)
        for s, hand in enumerate((ref.left_hand, ref.right_hand)):
            if hand is None:
                assert hands.confidence[k, s] < 0
                continue
            assert np.isclose(hands.confidence[k, s], hand.confidence)
            assert np.allclose(hands.landmarks[k, s], np.asarray(hand.landmark_positions_device), atol=1e-9)
            assert np.allclose(hands.T_device_wrist[k, s], hand.transform_device_wrist.to_matrix(), atol=1e-9)
    traj = rec.trajectory()
    vio = provider.get_stream_id_from_label("vio_high_frequency")
    first = provider.get_vio_high_freq_data_by_index(vio, 0)
    assert np.allclose(traj.T_world_device[0], first.transform_odometry_device.to_matrix(), atol=1e-9)


def test_missing_vrs_is_a_clear_error(tmp_path: Path) -> None:
    from click.testing import CliRunner

    from aria2mano.cli import main

    result = CliRunner().invoke(main, ["extract", str(tmp_path / "nope.vrs"), "-o", str(tmp_path / "out")])
    assert result.exit_code == 2
    assert "Traceback" not in result.output
    assert "nope.vrs" in result.output


def test_online_calibration_rescaled_like_projectaria_tools() -> None:
    calibration = pytest.importorskip("projectaria_tools.core.calibration")
    mps = pytest.importorskip("projectaria_tools.core.mps")
    from aria2mano.io.vrs import online_camera

    path = (
        Path(__file__).parents[3]
        / "../shared/reference/aria/gen1/mps_sample/trajectory/online_calibration.jsonl"
    )
    if not path.exists():
        pytest.skip("reference MPS samples not available")
    records = mps.read_online_calibration(str(path))
    t_ns = int(records[5].tracking_timestamp.total_seconds() * 1e9)
    for label, size in (("camera-slam-left", (640, 480)), ("camera-rgb", (1408, 1408))):
        ours = online_camera(path, label, label, t_ns, size, device_version=calibration.DeviceVersion.Gen1)
        ref = records[5].get_camera_calib(label)
        if tuple(ref.get_image_size()) != size:
            ref = calibration.rescale_camera_calibration(ref, list(size), calibration.DeviceVersion.Gen1)
        assert (ours.width, ours.height) == size
        points = np.random.default_rng(0).normal(size=(50, 3)) + np.array([0.0, 0.0, 3.0])
        theirs = np.array([ref.project_no_checks(p) for p in points])
        assert np.abs(ours.project(points)[0] - theirs).max() < 1e-6
        assert np.allclose(ours.T_device_camera, ref.get_transform_device_camera().to_matrix())


def test_a_failed_extract_leaves_nothing_and_a_full_folder_is_refused(tmp_path: Path, monkeypatch) -> None:
    """The extract is written into a hidden sibling and renamed when complete: a failure in the
    middle of the frames leaves neither OUTPUT nor the sibling; a non-empty OUTPUT is refused."""
    pytest.importorskip("projectaria_tools.core.data_provider")
    if not GEN2.exists():
        pytest.skip("reference Gen 2 recording not available")
    from aria2mano.errors import InputError
    from aria2mano.io import vrs

    written = []

    def failing_write(path: Path, image: np.ndarray) -> None:
        written.append(path)
        if len(written) == 3:
            raise OSError("disk full")
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(b"frame")

    monkeypatch.setattr(vrs, "_write_image", failing_write)
    out = tmp_path / "rec"
    with pytest.raises(OSError, match="disk full"):
        extract(GEN2.resolve(), out, progress=False)
    assert written
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []
    out.mkdir()
    (out / "something.txt").write_text("mine")
    with pytest.raises(InputError, match="exists and is not empty"):
        extract(GEN2.resolve(), out, progress=False)
    assert [p.name for p in out.iterdir()] == ["something.txt"]
