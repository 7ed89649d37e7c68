"""``aria2mano export``: processed recordings -> the dataset (``hug.dataset`` v1, formats §6).

For every accepted recording the fitted grasp (world frame) is carried into each frame before
the hand appears through the camera poses, and the paper's filters decide which frames become
entries (the paper's data pipeline): frame index in [20, grasp − 10), the annotation frame dropped, ≥ 60 %
confident depth, an object mask with at least one grasp landmark on it, ≥ 5 grasp landmarks in
the image, no tracked hand in the image. RGB frames are cropped to 75 % of the width without the
top 25 %; every view is resized to 224 x 224 (depth and mask by nearest neighbour).

Each job writes its own tar shards and ``index/part-<job>.csv``; ``merge`` assigns ranks and
subsets and writes ``index.csv`` and ``dataset.json``. Ranks are video-level: recordings are
ordered by sha256(f"{seed}:{recording}") and entries inside a recording by sha256 of their key,
so a subset of whole recordings is a prefix of the next one.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import multiprocessing
import tarfile
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass
from pathlib import Path

import cv2
import numpy as np
from scipy import ndimage

from aria2mano import __version__
from aria2mano.errors import InputError
from aria2mano.hand.canonical import CanonicalHand, save_canonical_hand
from aria2mano.io.atomic import atomic_path
from aria2mano.io.recording import read_recording
from aria2mano.pipeline.fit import load_fit
from aria2mano.pipeline.hands import hands_at
from aria2mano.pipeline.images import read_depth, read_png
from aria2mano.pipeline.recovered import not_exportable
from aria2mano.pipeline.status import write_json
from aria2mano.pipeline.views import VIEW_LABELS, PinholeView, pinhole_view

INDEX_COLUMNS = (
    "key",
    "rank",
    "shard",
    "recording",
    "timestamp_ns",
    "frame_index",
    "camera",
    "camera_kind",
    "location",
)


@dataclass(frozen=True)
class ExportParams:
    min_frame_index: int = 20
    frames_before_grasp: int = 10
    min_confident_depth: float = 0.6
    min_landmarks_in_image: int = 5
    rgb_crop_width: float = 0.75
    rgb_crop_top_drop: float = 0.25
    include_gray: bool = True
    include_pending: bool = False
    image_size: int = 224
    shard_entries: int = 1000
    seed: int = 0


@dataclass
class Entry:
    key: str
    kind: str
    image: np.ndarray
    depth: np.ndarray
    mask: np.ndarray
    record: dict


def crop_window(kind: str, width: int, height: int, p: ExportParams) -> tuple[int, int, int, int]:
    """(x0, y0, w, h) of the window that becomes the 224 image."""
    if kind != "rgb":
        return 0, 0, width, height
    w = round(width * p.rgb_crop_width)
    y0 = round(height * p.rgb_crop_top_drop)
    return (width - w) // 2, y0, w, height - y0


def _grasp_in_camera(grasp: dict, T_camera_world: np.ndarray) -> dict:
    R, t = T_camera_world[:3, :3], T_camera_world[:3, 3]
    return {
        "wrist_position": (R @ grasp["wrist_position"] + t).tolist(),
        "wrist_rotation": (R @ grasp["wrist_rotation"]).tolist(),
        "finger_rotations": grasp["finger_rotations"].tolist(),
        "landmarks": (grasp["landmarks"] @ R.T + t).tolist(),
    }


def recording_entries(work: Path, hand: CanonicalHand, p: ExportParams) -> tuple[list[Entry], str]:
    """The entries of one processed recording, or ([], reason) when it is not exported."""
    why = not_exportable(work, p.include_pending)
    if why:
        return [], why
    source = json.loads((work / "source.json").read_text())
    rec = read_recording(source["recording"])
    fit_doc, fit = load_fit(work / "mano_fit")
    if fit_doc["hand_checksum"] != hand.checksum:
        raise InputError(
            f"{work}: fitted with hand {fit_doc['hand_checksum'][:12]}, exporting {hand.checksum[:12]}"
        )
    t_grasp = fit_doc["grasp_timestamp_ns"]
    row = list(fit["view_id"]).index("grasp")
    grasp = {
        k: fit[k][row].astype(np.float64)
        for k in ("wrist_position", "wrist_rotation", "finger_rotations", "landmarks")
    }
    prompts = json.loads((work / "prompts" / "prompts.json").read_text())["points"]
    annotated = {(q["camera"], q["timestamp_ns"]) for q in prompts}
    traj, tracking = rec.trajectory(), rec.hand_tracking()
    grasp_index = int(np.argmin(np.abs(rec.rgb.timestamps_ns - t_grasp)))
    labels = [
        label for label in VIEW_LABELS if label in rec.cameras and (p.include_gray or label == "camera-rgb")
    ]
    entries = []
    for label in labels:
        view = pinhole_view(rec.cameras[label])
        t_all = view.stream.timestamps_ns
        frames = [
            k
            for k in range(len(t_all))
            if p.min_frame_index <= k < grasp_index - p.frames_before_grasp
            and (label, int(t_all[k])) not in annotated
        ]
        if not frames:
            continue
        t = t_all[frames]
        poses = traj.at(t) @ view.T_device_camera
        hands = hands_at(t, tracking, traj)
        for j, k in enumerate(frames):
            entry = _entry(
                rec, view, work, int(k), int(t[j]), poses[j], hands.landmarks[j], grasp, t_grasp, hand, p
            )
            if entry is not None:
                entries.append(entry)
    return entries, "" if entries else "no frame passed the filters"


def _entry(
    rec,
    view: PinholeView,
    work: Path,
    k: int,
    t_ns: int,
    T_world_camera: np.ndarray,
    hands: np.ndarray,
    grasp: dict,
    t_grasp: int,
    hand: CanonicalHand,
    p: ExportParams,
) -> Entry | None:
    T_camera_world = np.linalg.inv(T_world_camera)
    for side in range(2):  # no tracked hand in view: the frame must show the object alone
        present = np.isfinite(hands[side]).all(-1)
        if present.any() and view.project_world(T_world_camera, hands[side][present])[1].any():
            return None
    kind = "rgb" if view.label == "camera-rgb" else "gray"
    x0, y0, w, h = crop_window(kind, view.width, view.height, p)
    mask = read_png(work / "masks" / view.label / f"{t_ns}.mask.png")[y0 : y0 + h, x0 : x0 + w] > 0
    depth = read_depth(work / "depth" / view.label / f"{t_ns}.depth.png")[y0 : y0 + h, x0 : x0 + w]
    if not mask.any() or (depth > 0).mean() < p.min_confident_depth:
        return None
    uv, inside = view.project_world(T_world_camera, grasp["landmarks"])
    uv = uv - [x0, y0]
    inside &= (uv[:, 0] >= 0) & (uv[:, 1] >= 0) & (uv[:, 0] <= w - 1) & (uv[:, 1] <= h - 1)
    if inside.sum() < p.min_landmarks_in_image:
        return None
    ui = np.round(uv[inside]).astype(int)
    if not mask[ui[:, 1], ui[:, 0]].any():
        return None
    size = p.image_size
    image = view.image(k)[y0 : y0 + h, x0 : x0 + w]
    image = cv2.resize(image, (size, size), interpolation=cv2.INTER_AREA)
    depth = cv2.resize(depth, (size, size), interpolation=cv2.INTER_NEAREST)
    mask = cv2.resize(mask.astype(np.uint8) * 255, (size, size), interpolation=cv2.INTER_NEAREST)
    if not mask.any():
        return None
    sx, sy = size / w, size / h
    K = view.K.copy()
    K[0, 2] -= x0
    K[1, 2] -= y0
    K = np.diag([sx, sy, 1.0]) @ K
    K[0, 2] += (sx - 1) / 2  # pixel centres: (0, 0) is the centre of the top-left pixel
    K[1, 2] += (sy - 1) / 2
    inner = ndimage.distance_transform_edt(mask > 0)
    cv_, cu = np.unravel_index(int(np.argmax(inner)), inner.shape)
    key = f"{rec.id}__{view.label}__{t_ns}"
    record = {
        "format": "hug.dataset_entry",
        "version": 1,
        "key": key,
        "recording": rec.id,
        "camera": view.label,
        "camera_kind": kind,
        "location": rec.location,
        "timestamp_ns": t_ns,
        "frame_index": k,
        "grasp_timestamp_ns": int(t_grasp),
        "width": size,
        "height": size,
        "K": K.tolist(),
        "crop": {
            "x0": x0,
            "y0": y0,
            "w": w,
            "h": h,
            "source_K": view.K.tolist(),
            "source_width": view.width,
            "source_height": view.height,
        },
        "T_world_camera": T_world_camera.tolist(),
        "click": [int(cu), int(cv_)],
        "grasp": _grasp_in_camera(grasp, T_camera_world),
        "hand_checksum": hand.checksum,
        "side": hand.header["side"],
        "quality": {
            "confident_depth_fraction": float((depth > 0).mean()),
            "landmarks_in_image": int(inside.sum()),
        },
        "rank_key": hashlib.sha256(key.encode()).hexdigest(),
    }
    return Entry(key, kind, image, depth, mask, record)


def _png(array: np.ndarray) -> bytes:
    return cv2.imencode(".png", array)[1].tobytes()


def _members(e: Entry) -> list[tuple[str, bytes]]:
    if e.kind == "rgb":
        image = (
            ".rgb.jpg",
            cv2.imencode(".jpg", cv2.cvtColor(e.image, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, 95])[
                1
            ].tobytes(),
        )
    else:
        image = (".gray.png", _png(e.image))
    depth_mm = np.clip(np.round(e.depth * 1000), 0, 65535).astype(np.uint16)
    return [
        (e.key + image[0], image[1]),
        (e.key + ".depth.png", _png(depth_mm)),
        (e.key + ".mask.png", _png(e.mask)),
        (e.key + ".json", json.dumps(e.record).encode()),
    ]


def _write_shard(path: Path, entries: list[Entry]) -> None:
    with atomic_path(path) as tmp, tarfile.open(tmp, "w") as tar:
        for e in entries:
            for name, data in _members(e):
                info = tarfile.TarInfo(name)
                info.size, info.mtime = len(data), 0  # reproducible tars
                tar.addfile(info, io.BytesIO(data))


def _entries_of(args: tuple[Path, CanonicalHand, ExportParams]) -> tuple[list[Entry], str]:
    work, hand, p = args
    try:
        return recording_entries(work, hand, p)
    except (InputError, OSError, KeyError, ValueError) as exc:  # one bad recording fails alone
        return [], f"failed: {exc}"


def _job_fingerprint(works: list[Path], hand: CanonicalHand, p: ExportParams) -> str:
    """What the job's output depends on: its recordings' finished stages, the hand, the filters."""
    stamps = []
    for work in works:
        review = work / "review" / "review.json"
        fits = work / "mano_fit" / "status.json"
        stamps.append([work.name, *(f.read_text() if f.exists() else "" for f in (review, fits))])
    text = json.dumps({"works": stamps, "hand": hand.checksum, "params": asdict(p)}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def export_job(
    works: list[Path],
    out: Path,
    hand: CanonicalHand,
    p: ExportParams,
    job: int = 0,
    workers: int = 1,
    progress: bool = True,
) -> dict:
    """Export one job's recordings into ``shards/part-<job>-*.tar`` and ``index/part-<job>.csv``.

    Recordings are read in a process pool. A job whose summary records the same fingerprint
    (recordings, reviews, fits, hand and filters) and whose shards all exist is not redone."""
    from tqdm import tqdm

    summary_path = out / "index" / f"part-{job:03d}.json"
    fp = _job_fingerprint(works, hand, p)
    if summary_path.exists():
        old = json.loads(summary_path.read_text())
        if old.get("fingerprint") == fp and all((out / s).exists() for s in old.get("shards", [])):
            return {**old, "resumed": True}
    rows, skipped, pending, seq, shards = [], {}, [], 0, []
    jobs = [(w, hand, p) for w in works]
    bar = tqdm(total=len(works), desc="export", unit="rec", disable=not progress)
    pool = (
        ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) if workers > 1 else None
    )
    try:
        results = pool.map(_entries_of, jobs) if pool else map(_entries_of, jobs)
        for k, (entries, reason) in enumerate(results):
            bar.update()
            if not entries:
                skipped[works[k].name] = reason
            pending.extend(entries)
            while len(pending) >= p.shard_entries or (pending and k == len(works) - 1):
                chunk, pending = pending[: p.shard_entries], pending[p.shard_entries :]
                rel = f"shards/part-{job:03d}-{seq:06d}.tar"
                _write_shard(out / rel, chunk)
                shards.append(rel)
                seq += 1
                for e in chunk:
                    r = e.record
                    rows.append(
                        {
                            "key": e.key,
                            "rank": "",
                            "shard": rel,
                            "recording": r["recording"],
                            "timestamp_ns": r["timestamp_ns"],
                            "frame_index": r["frame_index"],
                            "camera": r["camera"],
                            "camera_kind": r["camera_kind"],
                            "location": r["location"],
                        }
                    )
    finally:
        bar.close()
        if pool:
            pool.shutdown()
    _write_index(out / "index" / f"part-{job:03d}.csv", rows)
    summary = {"job": job, "entries": len(rows), "skipped": skipped, "shards": shards, "fingerprint": fp}
    write_json(summary_path, summary, sort_keys=True)
    return summary


def _write_index(path: Path, rows: list[dict]) -> None:
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=INDEX_COLUMNS)
        w.writeheader()
        w.writerows(rows)


def parse_subsets(text: str) -> list[int]:
    sizes = []
    for part in filter(None, (s.strip() for s in text.split(","))):
        scale = {"k": 1_000, "m": 1_000_000}.get(part[-1].lower(), 1)
        try:
            sizes.append(int(float(part[:-1] if scale > 1 else part) * scale))
        except ValueError:
            raise InputError(f"--subsets: {part!r}: expected a size like 25k, 1m or 500") from None
    return sorted(sizes)


def merge(out: Path, hand: CanonicalHand, p: ExportParams, subsets: list[int], name: str) -> dict:
    """Ranks, subsets, ``index.csv``, ``hand.npz`` and ``dataset.json`` from every job's index."""
    rows = []
    for part in sorted((out / "index").glob("part-*.csv")):
        with open(part, newline="") as f:
            rows.extend(csv.DictReader(f))
    if not rows:
        raise InputError(f"{out}: no entries to merge (did every recording fail the filters?)")

    def video(rec_id: str) -> str:
        return hashlib.sha256(f"{p.seed}:{rec_id}".encode()).hexdigest()

    rows.sort(key=lambda r: (video(r["recording"]), hashlib.sha256(r["key"].encode()).hexdigest()))
    for rank, r in enumerate(rows):
        r["rank"] = rank
    _write_index(out / "index.csv", rows)
    save_canonical_hand(hand, out / "hand.npz")
    # Video-level subsets: whole recordings in rank order, as many as fit in each size.
    per_video: list[tuple[str, int]] = []
    for r in rows:
        if not per_video or per_video[-1][0] != r["recording"]:
            per_video.append((r["recording"], 0))
        per_video[-1] = (per_video[-1][0], per_video[-1][1] + 1)
    subset_docs = []
    for size in subsets:
        total = 0
        for _, count in per_video:
            if total + count > size and total > 0:
                break
            total += count
        subset_docs.append({"name": _size_name(size), "size": total})
    subset_docs.append({"name": "all", "size": len(rows)})
    shards = sorted({r["shard"] for r in rows})
    locations = {r["recording"]: r["location"] for r in rows}
    doc = {
        "format": "hug.dataset",
        "version": 1,
        "name": name,
        "hand": "hand.npz",
        "hand_checksum": hand.checksum,
        "image_size": [p.image_size, p.image_size],
        "index": "index.csv",
        "counts": {
            "entries": len(rows),
            "rgb": sum(r["camera_kind"] == "rgb" for r in rows),
            "gray": sum(r["camera_kind"] == "gray" for r in rows),
            "recordings": len(locations),
            "grasps": len(locations),
            "shards": len(shards),
        },
        "cameras": [
            {"label": c, "kind": k, "entries": sum(r["camera"] == c for r in rows)}
            for c, k in sorted({(r["camera"], r["camera_kind"]) for r in rows})
        ],
        "subsets": subset_docs,
        "shards": [
            {
                "path": s,
                "entries": sum(r["shard"] == s for r in rows),
                "sha256": hashlib.sha256((out / s).read_bytes()).hexdigest(),
            }
            for s in shards
        ],
        "filters": {k: v for k, v in asdict(p).items() if k not in ("shard_entries", "seed", "image_size")},
        "recordings": [
            {"id": k, "location": v, "entries": sum(r["recording"] == k for r in rows)}
            for k, v in sorted(locations.items())
        ],
        "seed": p.seed,
        "created_by": f"aria2mano {__version__}",
        "created_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }
    write_json(out / "dataset.json", doc, sort_keys=True)
    return doc


def _size_name(size: int) -> str:
    for unit, scale in (("m", 1_000_000), ("k", 1_000)):
        if size >= scale and size % scale == 0:
            return f"{size // scale}{unit}"
    return str(size)
