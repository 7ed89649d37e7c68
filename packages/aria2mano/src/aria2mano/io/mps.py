"""Aria MPS CSVs: the closed-loop trajectory and hand tracking (v1 and v2), read and written.

Columns are Aria's, in Aria's order (docs/formats.md §4). Times on disk are microseconds of the
device clock; in memory they are integer nanoseconds. Quaternions are x, y, z, w on disk and
become rotation matrices here. Landmarks stay in Aria-21 order and the device frame (metres).
"""

from __future__ import annotations

import csv
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from aria2mano.errors import InputError
from aria2mano.io.atomic import atomic_path

SIDES = ("left", "right")

TRAJECTORY_COLUMNS: tuple[str, ...] = (
    "graph_uid",
    "tracking_timestamp_us",
    "utc_timestamp_ns",
    *(f"{a}_world_device" for a in ("tx", "ty", "tz", "qx", "qy", "qz", "qw")),
    *(f"device_linear_velocity_{a}_device" for a in "xyz"),
    *(f"angular_velocity_{a}_device" for a in "xyz"),
    *(f"gravity_{a}_world" for a in "xyz"),
    "quality_score",
)
_POSE = tuple(f"{a}_world_device" for a in ("tx", "ty", "tz", "qx", "qy", "qz", "qw"))


def hand_tracking_columns(version: int) -> tuple[str, ...]:
    """The 143 (v1) or 155 (v2) columns of ``hand_tracking_results.csv``."""
    cols = ["tracking_timestamp_us"]
    for side in SIDES:
        cols.append(f"{side}_tracking_confidence")
        cols += [f"t{a}_{side}_landmark_{i}_device" for i in range(21) for a in "xyz"]
    for side in SIDES:
        cols += [f"{a}_{side}_device_wrist" for a in ("tx", "ty", "tz", "qx", "qy", "qz", "qw")]
    if version >= 2:
        for side in SIDES:
            for part in ("palm", "wrist"):
                cols += [f"n{a}_{side}_{part}_device" for a in "xyz"]
    return tuple(cols)


@dataclass(frozen=True)
class Trajectory:
    """T_world_device (N, 4, 4) at times ``t_ns`` (N,), increasing; world z up, metres.

    ``R_up_source`` is the rotation :func:`read_trajectory` applied to make the file's world
    z-up (identity when the file's gravity already points down z, as MPS writes it)."""

    t_ns: np.ndarray
    T_world_device: np.ndarray
    R_up_source: np.ndarray = field(default_factory=lambda: np.eye(3))

    def at(self, t_ns: np.ndarray | int) -> np.ndarray:
        """Poses at the given times: linear in translation, slerp in rotation; times outside the
        recorded span clamp to its ends."""
        t = np.clip(np.atleast_1d(np.asarray(t_ns, dtype=np.int64)), self.t_ns[0], self.t_ns[-1])
        i = np.clip(np.searchsorted(self.t_ns, t, side="right") - 1, 0, len(self.t_ns) - 2)
        span = np.maximum(self.t_ns[i + 1] - self.t_ns[i], 1)
        w = ((t - self.t_ns[i]) / span)[:, None]
        if len(self.t_ns) == 1:
            return np.repeat(self.T_world_device[:1], len(t), axis=0)
        r0 = Rotation.from_matrix(self.T_world_device[i, :3, :3])
        r1 = Rotation.from_matrix(self.T_world_device[i + 1, :3, :3])
        delta = (r0.inv() * r1).as_rotvec()
        out = np.tile(np.eye(4), (len(t), 1, 1))
        out[:, :3, :3] = (r0 * Rotation.from_rotvec(delta * w)).as_matrix()
        out[:, :3, 3] = (1 - w) * self.T_world_device[i, :3, 3] + w * self.T_world_device[i + 1, :3, 3]
        return out


@dataclass(frozen=True)
class HandTracking:
    """Per row: ``t_ns`` (N,); ``confidence`` (N, 2) for left, right (−1 = missing);
    ``landmarks`` (N, 2, 21, 3) device frame, Aria-21 order; ``T_device_wrist`` (N, 2, 4, 4)."""

    t_ns: np.ndarray
    confidence: np.ndarray
    landmarks: np.ndarray
    T_device_wrist: np.ndarray
    version: int

    def tracked(self, side: str) -> np.ndarray:
        """Rows where the hand is present (confidence > 0, as Aria's reader)."""
        return self.confidence[:, SIDES.index(side)] > 0


def _rows(path: Path, required: tuple[str, ...]) -> tuple[list[str], list[list[str]]]:
    try:
        with open(path, newline="") as f:
            reader = csv.reader(f)
            header = [h.strip() for h in next(reader, [])]
            rows = list(reader)
    except OSError as exc:
        raise InputError(f"{path}: cannot read ({exc.strerror})") from None
    missing = [c for c in required if c not in header]
    if missing:
        raise InputError(f"{path}: missing column {missing[0]!r} ({len(missing)} missing)")
    return header, rows


def _table(path: Path, header: list[str], rows: list[list[str]], columns: tuple[str, ...]) -> np.ndarray:
    """The named columns as float64 (N, len(columns)); a short or non-numeric row is an error
    that names its line."""
    idx = [header.index(c) for c in columns]
    out = np.empty((len(rows), len(columns)))
    for n, row in enumerate(rows):
        try:
            out[n] = [float(row[i]) for i in idx]
        except (IndexError, ValueError):
            raise InputError(f"{path}: line {n + 2}: expected {len(header)} numeric fields") from None
    return out


def _check_times(path: Path, t_us: np.ndarray) -> np.ndarray:
    if len(t_us) == 0:
        raise InputError(f"{path}: no rows")
    if np.any(np.diff(t_us) <= 0):
        line = int(np.argmax(np.diff(t_us) <= 0)) + 3
        raise InputError(f"{path}: line {line}: tracking_timestamp_us must increase")
    return np.round(t_us * 1000).astype(np.int64)


def _rotations(path: Path, q_xyzw: np.ndarray, what: str) -> np.ndarray:
    norm = np.linalg.norm(q_xyzw, axis=1)
    bad = ~np.isfinite(norm) | (np.abs(norm - 1) > 1e-3)
    if bad.any():
        raise InputError(f"{path}: line {int(np.argmax(bad)) + 2}: {what}: expected a unit quaternion")
    return Rotation.from_quat(q_xyzw).as_matrix()  # scipy takes x, y, z, w like Aria


GRAVITY = tuple(f"gravity_{a}_world" for a in "xyz")
GRAVITY_M_S2 = 9.81


def up_rotation(gravity_world: np.ndarray) -> np.ndarray:
    """The rotation (3, 3) that turns ``gravity_world`` to point down z (the smallest such turn)."""
    g = np.asarray(gravity_world, float) / np.linalg.norm(gravity_world)
    down = np.array([0.0, 0.0, -1.0])
    axis, c = np.cross(g, down), float(g @ down)
    if np.linalg.norm(axis) < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])  # already down, or straight up
    return Rotation.from_rotvec(axis / np.linalg.norm(axis) * np.arccos(np.clip(c, -1, 1))).as_matrix()


def read_trajectory(path: str | os.PathLike[str]) -> Trajectory:
    """The trajectory, re-expressed in a z-up world when its ``gravity_*_world`` columns say the
    file's world is another way up (e.g. y-up): every stage that asks "what is up" (the table,
    the object's height) then works alike. Gravity far from 9.81 m/s² is an error."""
    path = Path(path)
    header, rows = _rows(path, ("tracking_timestamp_us", *_POSE))
    data = _table(path, header, rows, ("tracking_timestamp_us", *_POSE))
    if not np.isfinite(data).all():
        raise InputError(f"{path}: line {int(np.argmax(~np.isfinite(data).all(1))) + 2}: non-finite pose")
    t_ns = _check_times(path, data[:, 0])
    T = np.tile(np.eye(4), (len(data), 1, 1))
    T[:, :3, :3] = _rotations(path, data[:, 4:8], "q*_world_device")
    T[:, :3, 3] = data[:, 1:4]
    R = np.eye(3)
    if set(GRAVITY) <= set(header):
        gravity = np.nanmean(_table(path, header, rows, GRAVITY), axis=0)
        magnitude = float(np.linalg.norm(gravity))
        if not 0.8 * GRAVITY_M_S2 <= magnitude <= 1.2 * GRAVITY_M_S2:
            raise InputError(
                f"{path}: gravity_*_world: expected about {GRAVITY_M_S2} m/s², got "
                f"{magnitude:.3g} ({gravity.round(3).tolist()})"
            )
        R = up_rotation(gravity)
        T[:, :3, :] = np.einsum("ij,njk->nik", R, T[:, :3, :])
    return Trajectory(t_ns, T, R)


def read_hand_tracking(path: str | os.PathLike[str]) -> HandTracking:
    """Reads v1 or v2 (v2 has the normals). Missing hands keep confidence −1 and NaN landmarks;
    a tracked hand with non-finite landmarks is an error."""
    path = Path(path)
    v1 = hand_tracking_columns(1)
    header, rows = _rows(path, v1)
    version = 2 if set(hand_tracking_columns(2)) <= set(header) else 1
    data = _table(path, header, rows, v1)
    t_ns = _check_times(path, data[:, 0])
    n = len(data)
    conf = np.empty((n, 2))
    lms = np.full((n, 2, 21, 3), np.nan)
    wrist = np.tile(np.eye(4), (n, 2, 1, 1))
    for s, side in enumerate(SIDES):
        base = 1 + s * 64
        conf[:, s] = data[:, base]
        present = conf[:, s] > 0
        pts = data[:, base + 1 : base + 64].reshape(n, 21, 3)
        bad = present & ~np.isfinite(pts).all(axis=(1, 2))
        if bad.any():
            raise InputError(
                f"{path}: line {int(np.argmax(bad)) + 2}: {side} landmarks: expected finite values"
            )
        lms[present, s] = pts[present]
        w = data[:, 129 + 7 * s : 136 + 7 * s]
        if present.any():
            wrist[present, s, :3, :3] = _rotations(path, w[present, 3:7], f"{side} device_wrist")
            wrist[present, s, :3, 3] = w[present, :3]
    return HandTracking(t_ns, conf, lms, wrist, version)


def _write_csv(path: Path, columns: tuple[str, ...], rows: np.ndarray, int_columns: int) -> Path:
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for row in rows:
            w.writerow([str(int(v)) for v in row[:int_columns]] + [repr(float(v)) for v in row[int_columns:]])
    return path


def write_trajectory(path: str | os.PathLike[str], traj: Trajectory) -> Path:
    """Closed-loop trajectory CSV with Aria's columns; velocities are finite differences."""
    n = len(traj.t_ns)
    out = np.zeros((n, len(TRAJECTORY_COLUMNS)))
    out[:, 1] = traj.t_ns // 1000
    out[:, 2] = traj.t_ns
    out[:, 3:6] = traj.T_world_device[:, :3, 3]
    out[:, 6:10] = Rotation.from_matrix(traj.T_world_device[:, :3, :3]).as_quat()
    if n > 1:
        dt = np.gradient(traj.t_ns * 1e-9)
        v_world = np.gradient(traj.T_world_device[:, :3, 3], axis=0) / dt[:, None]
        out[:, 10:13] = np.einsum("nji,nj->ni", traj.T_world_device[:, :3, :3], v_world)
    out[:, 16:19] = [0.0, 0.0, -9.81]
    out[:, 19] = 1.0
    return _write_csv(Path(path), TRAJECTORY_COLUMNS, out, 3)


def write_hand_tracking(path: str | os.PathLike[str], ht: HandTracking) -> Path:
    """hand_tracking_results.csv v2. Missing hands are written with confidence −1 and zeros."""
    n = len(ht.t_ns)
    cols = hand_tracking_columns(2)
    out = np.zeros((n, len(cols)))
    out[:, 0] = ht.t_ns // 1000
    for s, side in enumerate(SIDES):
        present = ht.confidence[:, s] > 0
        base = 1 + s * 64
        out[:, base] = np.where(present, ht.confidence[:, s], -1.0)
        out[present, base + 1 : base + 64] = ht.landmarks[present, s].reshape(-1, 63)
        out[:, 129 + 7 * s + 6] = 1.0  # identity quaternion when missing
        if present.any():
            T = ht.T_device_wrist[present, s]
            out[present, 129 + 7 * s : 132 + 7 * s] = T[:, :3, 3]
            out[present, 132 + 7 * s : 136 + 7 * s] = Rotation.from_matrix(T[:, :3, :3]).as_quat()
            lm = ht.landmarks[present, s]
            wrist_normal = -T[:, :3, 1]  # Aria: the wrist normal is the −y column of T_device_wrist
            palm = np.cross(lm[:, 17] - lm[:, 5], lm[:, 8] - lm[:, 5])
            palm = palm / np.maximum(np.linalg.norm(palm, axis=1, keepdims=True), 1e-12)
            palm *= -1.0 if side == "right" else 1.0
            out[present, 143 + 6 * s : 146 + 6 * s] = palm
            out[present, 146 + 6 * s : 149 + 6 * s] = wrist_normal
    return _write_csv(Path(path), cols, out, 1)
