"""``aria2mano extract``: an Aria VRS file (+ MPS folder) -> an extracted recording (formats §4).

Reads through projectaria-tools (the optional extra ``aria2mano[aria]``):
- frames of the RGB and front SLAM cameras as recorded (RGB JPEG quality 95, gray PNG), named
  by their device-clock capture time;
- factory calibrations as the VRS provider gives them, i.e. already rescaled to the recorded
  resolution (Fisheye624, ``T_device_camera``, valid radius); for the SLAM cameras, the MPS
  online calibration (``online_calibration.jsonl``) nearest the middle of the recording instead
  when ``--mps`` has it, rescaled to the recorded resolution by projectaria-tools;
- the trajectory: MPS ``slam/closed_loop_trajectory.csv`` when ``--mps`` has one, else the
  on-device high-frequency VIO stream (gravity-aligned odometry frame, open loop);
- hand tracking: MPS ``hand_tracking/hand_tracking_results.csv`` when present, else the Gen 2
  on-device hand-tracking stream, written in the MPS v2 schema; with neither (a Gen 1 file
  without MPS), none: ``recording.json`` says ``"hand_tracking": null``, depth, prompts and masks
  still run, and the grasp stages reject the recording with reason ``no_hand_tracking``.

The trajectory and hand tracking are settled before any frame is written, and the whole
recording is written into a hidden sibling folder that becomes OUTPUT only once complete: a
failed extract leaves nothing behind.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
from pathlib import Path

import cv2
import numpy as np

from aria2mano.errors import InputError
from aria2mano.geometry.cameras import Camera
from aria2mano.io.atomic import atomic_path, write_json
from aria2mano.io.mps import HandTracking, Trajectory, write_hand_tracking, write_trajectory
from aria2mano.io.recording import write_recording_json

CAMERAS = ("camera-rgb", "slam-front-left", "slam-front-right")
VRS_SIGNATURE = b"VisionRe"  # the first bytes of every VRS file header
# Gen 1 names the front SLAM cameras differently; recordings use Gen 2's labels.
GEN1_LABELS = {"slam-front-left": "camera-slam-left", "slam-front-right": "camera-slam-right"}


def _provider(vrs: Path):
    try:
        from projectaria_tools.core import data_provider
    except ImportError:
        raise InputError("reading VRS needs projectaria-tools: pip install 'aria2mano[aria]'") from None
    if not vrs.is_file():
        raise InputError(f"{vrs}: no such VRS file")
    with vrs.open("rb") as f:
        signature = f.read(len(VRS_SIGNATURE))
    if signature != VRS_SIGNATURE:  # before projectaria-tools, which logs its own failure lines
        raise InputError(f"{vrs}: not a VRS file (it does not start with the VRS signature)")
    provider = data_provider.create_vrs_data_provider(str(vrs))
    if provider is None:
        raise InputError(f"{vrs}: projectaria-tools cannot open it as an Aria recording")
    return provider


def _ns(delta) -> int:
    """A datetime.timedelta of the device clock -> integer nanoseconds."""
    return (delta.days * 86_400 + delta.seconds) * 1_000_000_000 + delta.microseconds * 1_000


def _write_image(path: Path, image: np.ndarray) -> None:
    if image.ndim == 3:
        _, buf = cv2.imencode(".jpg", cv2.cvtColor(image, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, 95])
    else:
        _, buf = cv2.imencode(".png", image)
    with atomic_path(path) as tmp:
        tmp.write_bytes(buf.tobytes())


def _camera_from(calib, label: str) -> Camera:
    params = np.asarray(calib.get_projection_params(), dtype=np.float64)
    if params.shape != (15,):
        raise InputError(f"{label}: expected a Fisheye624 calibration, got {len(params)} parameters")
    width, height = (int(v) for v in calib.get_image_size())
    radius = calib.get_valid_radius() if hasattr(calib, "get_valid_radius") else None
    return Camera(
        label,
        "fisheye624",
        params,
        width,
        height,
        calib.get_transform_device_camera().to_matrix(),
        None if radius is None else float(radius),
    )


def online_camera(
    online_calibration: Path,
    source_label: str,
    label: str,
    t_ns: int,
    size: tuple[int, int],
    *,
    device_version,
) -> Camera | None:
    """The MPS online calibration of one camera at the record nearest ``t_ns``, rescaled to the
    recorded ``size`` with projectaria-tools' device-specific crop and scale (online records are
    stored at the sensor's full resolution). None when the file has no record of that camera."""
    from projectaria_tools.core import calibration, mps

    records = mps.read_online_calibration(str(online_calibration))
    if not records:
        return None
    record = min(records, key=lambda r: abs(_ns(r.tracking_timestamp) - t_ns))
    calib = record.get_camera_calib(source_label)
    if calib is None:
        return None
    if tuple(calib.get_image_size()) != tuple(size):
        calib = calibration.rescale_camera_calibration(calib, list(size), device_version)
    return _camera_from(calib, label)


def _trajectory(provider, mps: Path | None, out: Path) -> str:
    target = out / "slam" / "closed_loop_trajectory.csv"
    for rel in ("slam/closed_loop_trajectory.csv", "trajectory/closed_loop_trajectory.csv"):
        if mps is not None and (mps / rel).is_file():
            with atomic_path(target) as tmp:
                shutil.copyfile(mps / rel, tmp)
            return f"mps:{rel}"
    try:
        sid = provider.get_stream_id_from_label("vio_high_frequency")
    except Exception:  # older files lack the stream
        sid = None
    if sid is None or provider.get_num_data(sid) == 0:
        raise InputError("trajectory: no MPS closed-loop trajectory (mps) and no on-device VIO stream")
    rows = [provider.get_vio_high_freq_data_by_index(sid, i) for i in range(provider.get_num_data(sid))]
    t = np.array([_ns(r.tracking_timestamp) for r in rows], np.int64)
    T = np.array([r.transform_odometry_device.to_matrix() for r in rows])
    order = np.argsort(t, kind="stable")
    keep = np.r_[True, np.diff(t[order]) > 0]
    write_trajectory(target, Trajectory(t[order][keep], T[order][keep]))
    return "vio_high_frequency"


def _hand_tracking(provider, mps: Path | None, out: Path) -> str | None:
    """Write the hand tracking; its source, or None when the recording has none."""
    target = out / "hand_tracking" / "hand_tracking_results.csv"
    if mps is not None and (mps / "hand_tracking" / "hand_tracking_results.csv").is_file():
        with atomic_path(target) as tmp:
            shutil.copyfile(mps / "hand_tracking" / "hand_tracking_results.csv", tmp)
        return "mps"
    try:
        sid = provider.get_stream_id_from_label("handtracking")
    except Exception:
        sid = None
    if sid is None or provider.get_num_data(sid) == 0:
        return None
    rows = [provider.get_hand_pose_data_by_index(sid, i) for i in range(provider.get_num_data(sid))]
    n = len(rows)
    conf = np.full((n, 2), -1.0)
    lms = np.full((n, 2, 21, 3), np.nan)
    wrist = np.tile(np.eye(4), (n, 2, 1, 1))
    for k, r in enumerate(rows):
        for s, hand in enumerate((r.left_hand, r.right_hand)):
            if hand is None or hand.confidence <= 0:
                continue
            conf[k, s] = hand.confidence
            lms[k, s] = np.asarray(hand.landmark_positions_device)
            wrist[k, s] = hand.transform_device_wrist.to_matrix()
    t = np.array([_ns(r.tracking_timestamp) for r in rows], np.int64)
    write_hand_tracking(target, HandTracking(t, conf, lms, wrist, 2))
    return "on-device handtracking"


def default_id(vrs: Path) -> str:
    """``<parent folder>-<file stem>``, sanitised: public datasets call every file video.vrs."""
    folder = vrs.resolve().parent.name
    return (
        re.sub(r"[^A-Za-z0-9_-]", "-", f"{folder}-{vrs.stem}" if folder else vrs.stem).strip("-")
        or "recording"
    )


def extract(
    vrs: Path,
    out: Path,
    *,
    mps: Path | None = None,
    location: str = "",
    progress: bool = True,
    rec_id: str | None = None,
) -> Path:
    """Write the extracted recording of ``vrs`` into ``out`` (which must not hold anything yet);
    returns ``out``. ``rec_id`` defaults to :func:`default_id`."""
    rec_id = rec_id or default_id(vrs)
    if not re.fullmatch(r"[A-Za-z0-9_-]+", rec_id):
        raise InputError(f"rec_id: expected letters, digits, '_' or '-', got {rec_id!r}", param="rec_id")
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise InputError(f"{out}: exists and is not empty; remove it or choose another folder")
    provider = _provider(vrs)
    staging = out.parent / f".{out.name}.tmp-{os.getpid()}"
    shutil.rmtree(staging, ignore_errors=True)
    try:
        _extract_into(provider, vrs, staging, mps, location, progress, rec_id)
        if out.exists():
            out.rmdir()  # empty, checked above
        staging.rename(out)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return out


def _extract_into(
    provider, vrs: Path, out: Path, mps: Path | None, location: str, progress: bool, rec_id: str
):
    from tqdm import tqdm

    device = provider.get_device_calibration()
    # What needs no frames first: a recording that cannot be extracted fails before any is written.
    trajectory = _trajectory(provider, mps, out)
    hands = _hand_tracking(provider, mps, out)
    cameras = []
    online = None
    for rel in ("slam/online_calibration.jsonl", "trajectory/online_calibration.jsonl"):
        if mps is not None and (mps / rel).is_file():
            online = mps / rel
    labels_found = []
    for label in CAMERAS:
        source_label, sid = label, None
        for name in (label, GEN1_LABELS.get(label)):
            try:
                sid = provider.get_stream_id_from_label(name) if name else None
            except Exception:
                sid = None
            if sid is not None:
                source_label = name
                break
        if sid is not None and provider.get_num_data(sid) > 0:
            labels_found.append((label, source_label, sid))
    if not any(label == "camera-rgb" for label, _, _ in labels_found):
        raise InputError(f"{vrs}: no camera-rgb stream")
    for label, source_label, sid in labels_found:
        cam = _camera_from(device.get_camera_calib(source_label), label)
        count = provider.get_num_data(sid)
        if online is not None and label != "camera-rgb":  # MPS refines only the SLAM cameras online
            middle = provider.get_image_data_by_index(sid, count // 2)[1].capture_timestamp_ns
            version = provider.get_device_version()
            cam = (
                online_camera(
                    online, source_label, label, middle, (cam.width, cam.height), device_version=version
                )
                or cam
            )
        for i in tqdm(range(count), desc=label, unit="frame", disable=not progress):
            image, record = provider.get_image_data_by_index(sid, i)
            array = image.to_numpy_array()
            if array.shape[:2] != (cam.height, cam.width):
                raise InputError(
                    f"{vrs}: {label} frame {i} is {array.shape[1]}x{array.shape[0]}, "
                    f"its calibration {cam.width}x{cam.height}"
                )
            ext = "jpg" if array.ndim == 3 else "png"
            _write_image(out / "cameras" / label / f"{record.capture_timestamp_ns}.{ext}", array)
        write_json(out / "calibration" / f"{label}.json", cam.to_json(), sort_keys=False)
        cameras.append(
            {
                "label": label,
                "kind": "rgb" if label == "camera-rgb" else "gray",
                "calibration": f"calibration/{label}.json",
                "frames": f"cameras/{label}",
                "count": count,
            }
        )
    labels = {c["label"] for c in cameras}
    stereo = (
        [["slam-front-left", "slam-front-right"]] if {"slam-front-left", "slam-front-right"} <= labels else []
    )
    version = str(provider.get_device_version()).lower()
    write_recording_json(
        out,
        {
            "id": rec_id,
            "device": "aria_gen1" if "gen1" in version else "aria_gen2",
            "location": location,
            "tags": [f"trajectory:{trajectory}", f"hand_tracking:{hands or 'none'}"],
            "cameras": cameras,
            "stereo_pairs": stereo,
            "trajectory": "slam/closed_loop_trajectory.csv",
            "hand_tracking": None if hands is None else "hand_tracking/hand_tracking_results.csv",
            "source": {
                "vrs": vrs.name,
                "vrs_sha256": hashlib.sha256(vrs.read_bytes()).hexdigest(),
                "mps": None if mps is None else str(mps),
            },
            "seed": None,
            "created_by": "aria2mano extract",
        },
    )
