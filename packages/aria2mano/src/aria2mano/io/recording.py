"""The extracted-recording folder (``hug.recording`` v1, docs/formats.md §4): reader, validator
and the writer of its ``recording.json``.

A Recording is cheap to open: frames are listed, not decoded. ``read_recording`` validates the
whole folder and raises one InputError naming the first bad file or field.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import cv2
import numpy as np

from aria2mano.errors import InputError
from aria2mano.geometry.cameras import Camera, read_camera
from aria2mano.io.atomic import write_json
from aria2mano.io.mps import HandTracking, Trajectory, read_hand_tracking, read_trajectory
from aria2mano.paths import contained

FORMAT, VERSION = "hug.recording", 1
DEVICES = ("aria_gen2", "aria_gen1", "synthetic")
_ID = re.compile(r"^[A-Za-z0-9_-]+$")
_LABEL = re.compile(r"^[a-z0-9-]+$")
_FRAME = re.compile(r"^(\d+)\.(jpg|png)$")


@dataclass(frozen=True)
class CameraStream:
    """One camera: its calibration and its frames, sorted by device time (ns)."""

    label: str
    kind: str  # "rgb" or "gray"
    camera: Camera
    timestamps_ns: np.ndarray
    files: list[Path]
    calibration_file: Path | None = None

    def digest(self) -> str:
        """What this camera's data is, cheaply: the calibration's bytes and each frame's name,
        size and modification time (a changed or replaced frame changes it)."""
        h = hashlib.sha256(b"" if self.calibration_file is None else self.calibration_file.read_bytes())
        for path in self.files:
            st = path.stat()
            h.update(f"{path.name} {st.st_size} {st.st_mtime_ns}\n".encode())
        return h.hexdigest()

    def image(self, index: int) -> np.ndarray:
        """Frame ``index`` as stored: (H, W, 3) RGB or (H, W) gray, uint8."""
        path = self.files[index]
        flag = cv2.IMREAD_COLOR if self.kind == "rgb" else cv2.IMREAD_GRAYSCALE
        img = cv2.imread(str(path), flag)
        if img is None:
            raise InputError(f"{path}: cannot decode the image")
        return cv2.cvtColor(img, cv2.COLOR_BGR2RGB) if self.kind == "rgb" else img


@dataclass
class Recording:
    root: Path
    id: str
    device: str
    location: str
    tags: list[str]
    cameras: dict[str, CameraStream]
    stereo_pairs: list[tuple[str, str]]
    trajectory_file: Path
    hand_tracking_file: Path | None  # None: recorded without hand tracking (no grasp stages)
    seed: int | None = None
    doc: dict = field(default_factory=dict)

    def trajectory(self) -> Trajectory:
        return read_trajectory(self.trajectory_file)

    def hand_tracking(self) -> HandTracking:
        if self.hand_tracking_file is None:
            raise InputError(f"{self.root / 'recording.json'}: hand_tracking: this recording has none")
        return read_hand_tracking(self.hand_tracking_file)

    @property
    def rgb(self) -> CameraStream:
        return next(s for s in self.cameras.values() if s.kind == "rgb")

    @cached_property
    def input_digests(self) -> dict[str, str]:
        """A digest of each input the pipeline stages read (``INPUTS`` names them): the RGB and
        stereo cameras (calibration and frames), the trajectory and the hand tracking (their
        bytes). A stage's fingerprint covers the digests of what it reads, so replacing a file
        re-runs exactly the stages that read it."""
        stereo = hashlib.sha256()
        for label in sorted({label for pair in self.stereo_pairs for label in pair}):
            stereo.update(self.cameras[label].digest().encode())
        return {
            "rgb": self.rgb.digest(),
            "stereo": stereo.hexdigest(),
            "trajectory": _file_digest(self.trajectory_file),
            "hand_tracking": "none"
            if self.hand_tracking_file is None
            else _file_digest(self.hand_tracking_file),
        }


def _file_digest(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _load_doc(root: Path) -> dict:
    path = root / "recording.json"
    if not path.is_file():
        raise InputError(f"{root}: not an extracted recording (no recording.json)")
    try:
        doc = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}: invalid JSON ({exc.msg} at line {exc.lineno})") from None
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: expected UTF-8 JSON ({exc.reason} at byte {exc.start})") from None
    if not isinstance(doc, dict):
        raise InputError(f"{path}: expected a JSON object, got a {type(doc).__name__}")
    if doc.get("format") != FORMAT:
        raise InputError(f"{path}: format: expected {FORMAT!r}, got {doc.get('format')!r}")
    if doc.get("version") != VERSION:
        raise InputError(f"{path}: version: expected {VERSION}, got {doc.get('version')!r}")
    return doc


def _stream(root: Path, entry: dict, where: str) -> CameraStream:
    label = entry.get("label")
    if not isinstance(label, str) or not _LABEL.match(label):
        raise InputError(f"{where}: label: expected lowercase letters, digits and '-', got {label!r}")
    kind = entry.get("kind")
    if kind not in ("rgb", "gray"):
        raise InputError(f"{where}: kind: expected 'rgb' or 'gray', got {kind!r}")
    cal_path = contained(root, entry.get("calibration", f"calibration/{label}.json"), f"{where}: calibration")
    if not cal_path.is_file():
        raise InputError(f"{cal_path}: missing calibration of camera {label!r}")
    camera = read_camera(cal_path)
    folder = contained(root, entry.get("frames", f"cameras/{label}"), f"{where}: frames")
    if not folder.is_dir():
        raise InputError(f"{folder}: missing frames folder of camera {label!r}")
    named = []
    for p in folder.iterdir():
        m = _FRAME.match(p.name)
        if m is None:
            raise InputError(f"{p}: expected a frame named <timestamp_ns>.jpg or .png")
        named.append((int(m.group(1)), p))
    named.sort()
    if not named:
        raise InputError(f"{folder}: no frames")
    if "count" in entry and entry["count"] != len(named):
        raise InputError(f"{where}: count: recording.json says {entry['count']}, {folder} holds {len(named)}")
    stream = CameraStream(
        label, kind, camera, np.array([t for t, _ in named], np.int64), [p for _, p in named], cal_path
    )
    for i in {0, len(named) - 1}:
        img = stream.image(i)
        if img.shape[:2] != (camera.height, camera.width):
            raise InputError(
                f"{stream.files[i]}: size {img.shape[1]}x{img.shape[0]}, "
                f"calibration says {camera.width}x{camera.height}"
            )
    return stream


def read_recording(root: str | os.PathLike[str], check_tracks: bool = True) -> Recording:
    """Open and validate an extracted recording. ``check_tracks`` also parses both CSVs."""
    root = Path(root)
    doc = _load_doc(root)
    where = str(root / "recording.json")
    rec_id = doc.get("id")
    if not isinstance(rec_id, str) or not _ID.match(rec_id):
        raise InputError(f"{where}: id: expected [A-Za-z0-9_-]+, got {rec_id!r}")
    if doc.get("device") not in DEVICES:
        raise InputError(f"{where}: device: expected one of {', '.join(DEVICES)}, got {doc.get('device')!r}")
    entries = doc.get("cameras")
    if not isinstance(entries, list) or not entries:
        raise InputError(f"{where}: cameras: expected a non-empty list")
    cameras = {}
    for k, entry in enumerate(entries):
        s = _stream(root, entry, f"{where}: cameras[{k}]")
        cameras[s.label] = s
    if not any(s.kind == "rgb" for s in cameras.values()):
        raise InputError(f"{where}: cameras: expected one camera of kind 'rgb'")
    pairs = []
    for pair in doc.get("stereo_pairs", []):
        if len(pair) != 2 or any(p not in cameras or cameras[p].kind != "gray" for p in pair):
            raise InputError(f"{where}: stereo_pairs: {pair!r} must name two gray cameras of this recording")
        pairs.append((pair[0], pair[1]))
    traj = _existing(
        root,
        doc.get("trajectory", "slam/closed_loop_trajectory.csv"),
        "trajectory/closed_loop_trajectory.csv",
        where=f"{where}: trajectory",
    )
    hand_rel = doc.get("hand_tracking", "hand_tracking/hand_tracking_results.csv")
    # null: recorded without hand tracking
    hands = None if hand_rel is None else _existing(root, hand_rel, where=f"{where}: hand_tracking")
    rec = Recording(
        root,
        rec_id,
        doc["device"],
        str(doc.get("location", "")),
        list(doc.get("tags", [])),
        cameras,
        pairs,
        traj,
        hands,
        doc.get("seed"),
        doc,
    )
    if check_tracks:
        trajectory = rec.trajectory()
        if hands is not None:
            rec.hand_tracking()
        t = rec.rgb.timestamps_ns
        slack = 50_000_000  # 50 ms: a frame may sit just outside the 1 kHz trajectory's ends
        if t[0] < trajectory.t_ns[0] - slack or t[-1] > trajectory.t_ns[-1] + slack:
            raise InputError(f"{traj}: the trajectory does not cover the frames' time span")
    return rec


def _existing(root: Path, rel: str, legacy: str | None = None, *, where: str) -> Path:
    path = contained(root, rel, where)
    if not path.is_file() and legacy is not None and (root / legacy).is_file():
        return root / legacy
    if not path.is_file():
        raise InputError(f"{path}: missing")
    return path


def write_recording_json(root: Path, doc: dict) -> Path:
    """``recording.json`` with the format header; ``doc`` holds the other keys."""
    full = {"format": FORMAT, "version": VERSION, "time_domain": "device", **doc}
    return write_json(root / "recording.json", full, sort_keys=False)
