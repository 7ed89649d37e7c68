"""MPS CSVs: write/read round trips, Aria's sample files against projectaria-tools, bad rows."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from aria2mano.errors import InputError
from aria2mano.io.mps import (
    HandTracking,
    Trajectory,
    hand_tracking_columns,
    read_hand_tracking,
    read_trajectory,
    write_hand_tracking,
    write_trajectory,
)

MPS = Path(__file__).parents[3] / "../shared/reference/aria/gen1/mps_sample"


def _poses(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, :3, :3] = Rotation.random(n, random_state=seed).as_matrix()
    T[:, :3, 3] = rng.normal(size=(n, 3))
    return T


def test_column_counts() -> None:
    assert len(hand_tracking_columns(1)) == 143
    assert len(hand_tracking_columns(2)) == 155


def test_trajectory_round_trip_and_interpolation(tmp_path: Path) -> None:
    t = np.arange(5, dtype=np.int64) * 10_000_000 + 1_000_000_000
    traj = Trajectory(t, _poses(5))
    back = read_trajectory(write_trajectory(tmp_path / "t.csv", traj))
    assert np.array_equal(back.t_ns, t)
    assert np.allclose(back.T_world_device, traj.T_world_device, atol=1e-12)
    mid = back.at(t[1] + 5_000_000)[0]
    assert np.allclose(mid[:3, 3], traj.T_world_device[1:3, :3, 3].mean(0))
    assert np.allclose(back.at(t[2]), traj.T_world_device[2], atol=1e-9)


def test_hand_tracking_round_trip(tmp_path: Path) -> None:
    n = 4
    rng = np.random.default_rng(0)
    conf = np.array([[-1, 0.9], [-1, -1], [0.5, 0.8], [-1, 0.7]])
    lms = rng.normal(size=(n, 2, 21, 3))
    wrist = np.tile(np.eye(4), (n, 2, 1, 1))
    wrist[:, 1] = _poses(n)
    ht = HandTracking(np.arange(n, dtype=np.int64) * 1000 + 5000, conf, lms, wrist, 2)
    back = read_hand_tracking(write_hand_tracking(tmp_path / "h.csv", ht))
    assert back.version == 2
    assert np.array_equal(back.confidence, conf)
    seen = conf > 0
    assert np.allclose(back.landmarks[seen], lms[seen])
    assert np.isnan(back.landmarks[~seen]).all()
    assert np.allclose(back.T_device_wrist[:, 1][seen[:, 1]], wrist[:, 1][seen[:, 1]], atol=1e-12)


def test_bad_rows_name_the_line(tmp_path: Path) -> None:
    t = np.arange(3, dtype=np.int64) * 1_000_000
    path = write_trajectory(tmp_path / "t.csv", Trajectory(t, _poses(3)))
    lines = path.read_text().splitlines()
    (tmp_path / "short.csv").write_text("\n".join([*lines[:2], lines[2][:20], lines[3]]) + "\n")
    with pytest.raises(InputError, match=r"short.csv: line 3: expected 20 numeric fields"):
        read_trajectory(tmp_path / "short.csv")
    (tmp_path / "cols.csv").write_text("tracking_timestamp_us,tx_world_device\n1,2\n")
    with pytest.raises(InputError, match="missing column 'ty_world_device'"):
        read_trajectory(tmp_path / "cols.csv")
    swapped = [lines[0], lines[2], lines[1], lines[3]]
    (tmp_path / "order.csv").write_text("\n".join(swapped) + "\n")
    with pytest.raises(InputError, match="must increase"):
        read_trajectory(tmp_path / "order.csv")


def test_nan_landmarks_of_a_tracked_hand_are_an_error(tmp_path: Path) -> None:
    lms = np.zeros((2, 2, 21, 3))
    ht = HandTracking(
        np.array([1000, 2000]), np.array([[-1, 0.9], [-1, 0.9]]), lms, np.tile(np.eye(4), (2, 2, 1, 1)), 2
    )
    path = write_hand_tracking(tmp_path / "h.csv", ht)
    lines = path.read_text().splitlines()
    fields = lines[2].split(",")
    fields[70] = "nan"  # a right-hand landmark coordinate
    (tmp_path / "nan.csv").write_text("\n".join([lines[0], lines[1], ",".join(fields)]) + "\n")
    with pytest.raises(InputError, match="line 3: right landmarks: expected finite values"):
        read_hand_tracking(tmp_path / "nan.csv")


@pytest.mark.parametrize("name", ["hand_tracking_results_v1.csv", "hand_tracking_results_v2.csv"])
def test_aria_sample_hand_tracking_matches_projectaria_tools(name: str) -> None:
    mps = pytest.importorskip("projectaria_tools.core.mps")
    path = MPS / "hand_tracking" / name
    if not path.exists():
        pytest.skip("reference MPS samples not available")
    ours = read_hand_tracking(path)
    theirs = mps.hand_tracking.read_hand_tracking_results(str(path))
    assert len(theirs) == len(ours.t_ns)
    assert ours.version == (2 if "v2" in name else 1)
    for k, row in enumerate(theirs):
        assert int(row.tracking_timestamp.total_seconds() * 1e6) == ours.t_ns[k] // 1000
        for s, hand in enumerate((row.left_hand, row.right_hand)):
            if hand is None:
                assert ours.confidence[k, s] <= 0
                continue
            assert np.isclose(hand.confidence, ours.confidence[k, s])
            assert np.allclose(np.array(hand.landmark_positions_device), ours.landmarks[k, s], atol=1e-6)
            assert np.allclose(hand.transform_device_wrist.to_matrix(), ours.T_device_wrist[k, s], atol=1e-5)


@pytest.mark.parametrize(
    "name", ["closed_loop_trajectory_geo_available.csv", "closed_loop_trajectory_geo_missing.csv"]
)
def test_aria_sample_trajectory_matches_projectaria_tools(name: str) -> None:
    mps = pytest.importorskip("projectaria_tools.core.mps")
    path = MPS / "trajectory" / name
    if not path.exists():
        pytest.skip("reference MPS samples not available")
    ours = read_trajectory(path)
    theirs = mps.read_closed_loop_trajectory(str(path))
    assert len(theirs) == len(ours.t_ns)
    for k in range(0, len(theirs), max(1, len(theirs) // 50)):
        pose = theirs[k]
        assert int(pose.tracking_timestamp.total_seconds() * 1e6) == ours.t_ns[k] // 1000
        assert np.allclose(pose.transform_world_device.to_matrix(), ours.T_world_device[k], atol=1e-6)
