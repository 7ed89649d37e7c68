"""Synthetic training pairs: rendered views of a benchmark's objects x their oracle grasps, written
as a ``hug.dataset`` (docs/formats.md §6, ``source`` "synthetic") that ``hug train`` reads.

The way DexGraspNet- and Dex1B-style data are made: every physics-verified grasp of an object
is paired with many views of it. Each scene of the benchmark (a training world's ``grasps/``
folder, never a benchmark that is scored on) is rendered dressed from ``views`` cameras drawn
around it; every object with at least ``min_pixels`` labelled pixels in a view gives one entry
per oracle grasp:

- the image is the model's window (``model_window``): the largest square centred on the click
  (the labelled pixel deepest inside the object, as the benchmark clicks), shifted into the
  image and resized to 224 x 224 (RGB by area averaging; depth and mask by nearest neighbour);
  it is the window ``hug predict`` and ``hug bench`` cut from a frame, so training and scoring
  see the same framing;
- ``K`` the window's intrinsics, ``T_world_camera`` the camera in the scene's world frame and
  ``grasp`` the oracle grasp in the camera frame (metres).

Entries are written in a seeded random order across shards, so a shuffle buffer smaller than a
shard still mixes objects. ``recording`` is the object's name: the dataset's nested subsets
(whole "recordings" in rank order) are therefore subsets of distinct objects, each with all of
its grasps.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import re
import tarfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import cv2
import numpy as np
from tqdm import tqdm

from aria2mesh import __version__
from aria2mesh.bench.benchmark import bench_file, click_pixel, object_asset, read_bench
from aria2mesh.errors import InputError
from aria2mesh.io.atomic import atomic_path, write_json
from aria2mesh.io.canonical_hand import load_canonical_hand
from aria2mesh.io.grasps import read_grasps
from aria2mesh.sim.render import intrinsics, look_at

SIZE = 224  # the model's window, pixels (hug_grasp.io.rgbd_frame.SIZE)
CAMERA = "render"  # the entries' camera label (labels hold no "_")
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
class PairParams:
    """How the views are drawn. Cameras look at a point within ``target_jitter_m`` of the scene
    centre (0, 0, 0.05) from ``distance_m`` away, ``elevation_deg`` above the table, at any
    azimuth, with a vertical field of view of ``fovy_deg``: around the benchmark's own cameras
    (0.75 m, 45 deg) and a robot's head camera (0.5-0.9 m, 35-65 deg)."""

    views: int = 16  # per scene
    width: int = 640
    height: int = 480
    fovy_deg: float = 55.0
    distance_m: tuple[float, float] = (0.45, 0.9)
    elevation_deg: tuple[float, float] = (30.0, 65.0)
    target_jitter_m: float = 0.08
    min_pixels: int = 50  # an object smaller than this in a view gives no entry (the bench's rule)
    views_per_dress: int = 4  # views sharing one draw of the surroundings
    shard_entries: int = 1000
    seed: int = 0


def draw_cameras(scene: str, params: PairParams) -> list[tuple[np.ndarray, np.ndarray]]:
    """(K, T_world_camera) of a scene's ``params.views`` cameras, seeded by the scene's name."""
    rng = np.random.default_rng([params.seed, _name_seed(scene)])
    K = intrinsics(params.width, params.height, params.fovy_deg)
    cams = []
    for _ in range(params.views):
        d = rng.uniform(*params.distance_m)
        el = np.deg2rad(rng.uniform(*params.elevation_deg))
        az = rng.uniform(0.0, 2 * np.pi)
        target = np.array([*rng.uniform(-1, 1, 2) * params.target_jitter_m, 0.05])
        eye = target + d * np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        cams.append((K, look_at(eye, target)))
    return cams


def model_window(
    rgb: np.ndarray, depth: np.ndarray, mask: np.ndarray, K: np.ndarray, click: tuple[int, int]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, tuple[int, int], tuple[int, int, int]]:
    """The 224 x 224 window a grasp model sees around ``click`` (u, v): the largest square centred
    on it, shifted to stay inside the image. Returns (rgb, depth m, mask, K, click, (x0, y0, side)),
    K and click in the window's pixels. The same window as ``hug_grasp.io.rgbd_frame.model_view``
    (a cross-package test keeps them equal)."""
    h, w = depth.shape
    side = min(w, h)
    x0 = int(np.clip(click[0] - side // 2, 0, w - side))
    y0 = int(np.clip(click[1] - side // 2, 0, h - side))
    s = SIZE / side
    window = (slice(y0, y0 + side), slice(x0, x0 + side))
    image = cv2.resize(rgb[window], (SIZE, SIZE), interpolation=cv2.INTER_AREA)
    depth_w = cv2.resize(depth[window], (SIZE, SIZE), interpolation=cv2.INTER_NEAREST)
    mask_w = cv2.resize(mask[window].astype(np.uint8), (SIZE, SIZE), interpolation=cv2.INTER_NEAREST)
    Kw = np.array(K, dtype=float)
    Kw[0, 0] *= s
    Kw[1, 1] *= s
    Kw[0, 2] = (Kw[0, 2] - x0 + 0.5) * s - 0.5  # pixel centres map as (x + 0.5) * s - 0.5
    Kw[1, 2] = (Kw[1, 2] - y0 + 0.5) * s - 0.5
    u = int(np.clip(round((click[0] - x0 + 0.5) * s - 0.5), 0, SIZE - 1))
    v = int(np.clip(round((click[1] - y0 + 0.5) * s - 0.5), 0, SIZE - 1))
    return image, depth_w, mask_w, Kw, (u, v), (x0, y0, side)


def _name_seed(text: str) -> int:
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:8], "little")


def _png(array: np.ndarray) -> bytes:
    return cv2.imencode(".png", array)[1].tobytes()


def _jpeg(rgb: np.ndarray) -> bytes:
    return cv2.imencode(".jpg", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, 95])[
        1
    ].tobytes()


def _scene_entries(job: tuple) -> tuple[list[tuple[dict, list[tuple[str, bytes]]]], int]:
    """Every entry of one scene: (index row, tar members) pairs; and the views rendered."""
    import mujoco

    from aria2mesh.sim.dress import Surroundings, dress
    from aria2mesh.sim.render import SceneRenderer

    scene, scene_dir, grasps_by_object, hand_checksum, side, params = job
    cams = draw_cameras(scene, params)
    entries = []
    for start in range(0, len(cams), params.views_per_dress):
        spec = mujoco.MjSpec.from_file(str(Path(scene_dir) / "scene.xml"))
        dress(spec, Path(scene_dir), Surroundings.sample(f"{scene}:pairs:{params.seed}:{start}"))
        renderer = SceneRenderer(spec, params.width, params.height)
        try:
            for k in range(start, min(start + params.views_per_dress, len(cams))):
                K, T = cams[k]
                frame = renderer.render(K, T)
                T_camera_world = np.linalg.inv(T)
                for label, name in enumerate(renderer.object_names, start=1):
                    mask = frame.labels == label
                    if name not in grasps_by_object or mask.sum() < params.min_pixels:
                        continue
                    click = click_pixel(mask)
                    assert click is not None  # the mask has min_pixels pixels or more
                    image, depth, mask_w, Kw, click_w, (x0, y0, s) = model_window(
                        frame.rgb, frame.depth, mask, K, click
                    )
                    if not (mask_w.astype(bool) & (depth > 0)).any():
                        continue
                    g = grasps_by_object[name]
                    for j in range(len(g["pos"])):
                        entries.append(
                            _entry(
                                name, k, j, image, depth, mask_w * 255, Kw, click_w,
                                {"x0": x0, "y0": y0, "w": s, "h": s, "source_K": K.tolist(),
                                 "source_width": params.width, "source_height": params.height},
                                T, T_camera_world, g, hand_checksum, side, scene,
                            )
                        )  # fmt: skip
        finally:
            renderer.close()
    return entries, len(cams)


def _entry(
    name, k, j, image, depth, mask, K, click, crop, T, T_camera_world, g, hand_checksum, side, scene
) -> tuple[dict, list[tuple[str, bytes]]]:
    recording = re.sub(r"[^A-Za-z0-9_-]", "-", name)  # a key: no dots, no path separators
    t_ns = k * 1000 + j
    key = f"{recording}__{CAMERA}__{t_ns}"
    R, t = T_camera_world[:3, :3], T_camera_world[:3, 3]
    record = {
        "format": "hug.dataset_entry",
        "version": 1,
        "key": key,
        "recording": recording,
        "object_id": name,
        "camera": CAMERA,
        "camera_kind": "rgb",
        "location": scene,
        "timestamp_ns": t_ns,
        "frame_index": k,
        "grasp_timestamp_ns": t_ns,
        "grasp_index": j,
        "width": SIZE,
        "height": SIZE,
        "K": K.tolist(),
        "crop": crop,
        "T_world_camera": T.tolist(),
        "click": [int(click[0]), int(click[1])],
        "grasp": {
            "wrist_position": (R @ g["pos"][j] + t).tolist(),
            "wrist_rotation": (R @ g["rot"][j]).tolist(),
            "finger_rotations": g["fingers"][j].tolist(),
            "landmarks": (g["landmarks"][j] @ R.T + t).tolist(),
        },
        "hand_checksum": hand_checksum,
        "side": side,
        "quality": {
            "confident_depth_fraction": float((depth > 0).mean()),
            "landmarks_in_image": 21,
        },
        "rank_key": hashlib.sha256(key.encode()).hexdigest(),
    }
    depth_mm = np.clip(np.round(depth * 1000), 0, 65535).astype(np.uint16)
    members = [
        (key + ".rgb.jpg", _jpeg(image)),
        (key + ".depth.png", _png(depth_mm)),
        (key + ".mask.png", _png(mask.astype(np.uint8))),
        (key + ".json", json.dumps(record).encode()),
    ]
    row = {
        "key": key,
        "rank": 0,
        "shard": "",
        "recording": recording,
        "timestamp_ns": t_ns,
        "frame_index": k,
        "camera": CAMERA,
        "camera_kind": "rgb",
        "location": scene,
    }
    return row, members


def write_pairs(
    bench: Path,
    out: Path,
    params: PairParams | None = None,
    *,
    subsets: tuple[int, ...] = (),
    workers: int = 1,
    progress: bool = True,
) -> dict:
    """Render ``bench``'s scenes and write the synthetic dataset into ``out``; returns
    ``dataset.json``'s document. ``subsets``: object counts n of nested subsets besides ``all``,
    each named ``<n>obj``: the entries of the first n objects in rank order.

    Errors (``InputError``): a benchmark without scenes on disk or oracle grasps, a hand that is
    not the benchmark's, an output folder that already holds a dataset or lies inside the bench."""
    from concurrent.futures import ProcessPoolExecutor
    from multiprocessing import get_context

    params = params or PairParams()
    doc = read_bench(bench)
    bench, out = Path(bench).resolve(), Path(out).resolve()
    if out == bench or bench in out.parents or out in bench.parents:
        raise InputError(f"{out}: the output folder overlaps the benchmark {bench}")
    if (out / "dataset.json").exists():
        raise InputError(f"{out}: already holds a dataset (dataset.json); choose a new folder")
    hand = load_canonical_hand(bench_file(bench, doc, "hand"))
    if hand.checksum != doc["hand_checksum"]:
        raise InputError(
            f"{bench / doc['hand']}: checksum {hand.checksum} is not the bench's {doc['hand_checksum']}"
        )
    oracle_file = bench_file(bench, doc, "oracle")
    oracle = read_grasps(oracle_file)
    if oracle.object_id is None or len(oracle) == 0:
        raise InputError(f"{oracle_file}: no oracle grasps with object ids")
    if oracle.hand_checksum != hand.checksum:
        raise InputError(f"{oracle_file}: grasps of another hand ({oracle.hand_checksum})")
    by_object: dict[str, dict] = {}
    for name in sorted(set(oracle.object_id.tolist())):
        pick = np.flatnonzero(oracle.object_id == name)
        by_object[name] = {
            "pos": oracle.wrist_position[pick],
            "rot": oracle.wrist_rotation[pick],
            "fingers": oracle.finger_rotations[pick],
            "landmarks": oracle.landmarks[pick],
        }
    scenes: dict[str, Path] = {}
    for o in doc["objects"]:
        scene_dir = object_asset(bench, o).parent.parent
        if not (scene_dir / "scene.xml").is_file():
            raise InputError(f"{bench / 'bench.json'}: object {o['name']}: no scene.xml at {scene_dir}")
        scenes[o["scene"]] = scene_dir
    if subsets and max(subsets) > len(by_object):
        raise InputError(f"subsets: {max(subsets)} objects asked for, {len(by_object)} have oracle grasps")
    jobs = [
        (scene, str(scene_dir), {n: g for n, g in by_object.items() if n in _scene_objects(doc, scene)},
         hand.checksum, hand.side, params)
        for scene, scene_dir in sorted(scenes.items())
    ]  # fmt: skip
    out.mkdir(parents=True, exist_ok=True)
    bar = tqdm(total=len(jobs), desc="pairs", unit="scene", disable=not progress)
    entries: list[tuple[dict, list[tuple[str, bytes]]]] = []
    views = 0
    if workers > 1:
        with ProcessPoolExecutor(workers, mp_context=get_context("spawn")) as pool:
            for found, n in pool.map(_scene_entries, jobs):
                entries += found
                views += n
                bar.update()
    else:
        for job in jobs:
            found, n = _scene_entries(job)
            entries += found
            views += n
            bar.update()
    bar.close()
    if not entries:
        raise InputError(f"{bench}: no object was seen in any view ({views} views rendered)")
    seen = len({row["recording"] for row, _ in entries})
    if subsets and max(subsets) > seen:
        raise InputError(f"subsets: {max(subsets)} objects asked for, the views show {seen}")
    order = np.random.default_rng(params.seed).permutation(len(entries))
    shard_names = []
    for first in range(0, len(entries), params.shard_entries):
        shard = f"shards/part-000-{first // params.shard_entries:06d}.tar"
        shard_names.append(shard)
        (out / "shards").mkdir(exist_ok=True)
        with atomic_path(out / shard) as tmp, tarfile.open(tmp, "w") as tar:
            for i in order[first : first + params.shard_entries]:
                row, members = entries[i]
                row["shard"] = shard
                for member, data in members:
                    info = tarfile.TarInfo(member)
                    info.size, info.mtime = len(data), 0  # reproducible tars
                    tar.addfile(info, io.BytesIO(data))
    rows = [row for row, _ in entries]
    result = _write_index_and_doc(out, rows, shard_names, hand, bench, doc, params, subsets, views)
    return result


def _scene_objects(doc: dict, scene: str) -> set[str]:
    return {o["name"] for o in doc["objects"] if o["scene"] == scene}


def _write_index_and_doc(out, rows, shard_names, hand, bench, bench_doc, params, subsets, views) -> dict:
    """``index.csv`` (ranks: objects in sha256(seed:object) order, entries by sha256 of the key),
    ``hand.npz`` and ``dataset.json``, written last."""

    def order(r: dict) -> tuple[str, str]:
        return (
            hashlib.sha256(f"{params.seed}:{r['recording']}".encode()).hexdigest(),
            hashlib.sha256(r["key"].encode()).hexdigest(),
        )

    rows.sort(key=order)
    for rank, r in enumerate(rows):
        r["rank"] = rank
    with atomic_path(out / "index.csv") as tmp, open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=INDEX_COLUMNS)
        w.writeheader()
        w.writerows(rows)
    with atomic_path(out / "hand.npz") as tmp:
        tmp.write_bytes(bench_file(bench, bench_doc, "hand").read_bytes())
    per_object: list[tuple[str, int]] = []
    for r in rows:
        if not per_object or per_object[-1][0] != r["recording"]:
            per_object.append((r["recording"], 0))
        per_object[-1] = (per_object[-1][0], per_object[-1][1] + 1)
    grasp_of = lambda r: (r["recording"], int(r["timestamp_ns"]) % 1000)  # (object, oracle grasp)
    subset_docs = []
    for n in sorted(subsets):
        size = sum(count for _, count in per_object[:n])
        distinct = len({grasp_of(r) for r in rows[:size]})
        subset_docs.append({"name": f"{n}obj", "size": size, "objects": n, "grasps": distinct})
    grasps = {grasp_of(r) for r in rows}
    subset_docs.append({"name": "all", "size": len(rows), "objects": len(per_object), "grasps": len(grasps)})
    locations = {r["recording"]: r["location"] for r in rows}
    doc = {
        "format": "hug.dataset",
        "version": 1,
        "name": out.name,
        "source": "synthetic",
        "synthetic": {
            "bench": str(bench),
            "bench_sha256": hashlib.sha256((bench / "bench.json").read_bytes()).hexdigest(),
            "views_rendered": views,
            "params": asdict(params),
        },
        "hand": "hand.npz",
        "hand_checksum": hand.checksum,
        "image_size": [SIZE, SIZE],
        "index": "index.csv",
        "counts": {
            "entries": len(rows),
            "rgb": len(rows),
            "gray": 0,
            "recordings": len(locations),
            "objects": len(locations),
            "grasps": len(grasps),
            "shards": len(shard_names),
        },
        "cameras": [{"label": CAMERA, "kind": "rgb", "entries": len(rows)}],
        "subsets": subset_docs,
        "shards": [
            {
                "path": s,
                "entries": sum(r["shard"] == s for r in rows),
                "sha256": hashlib.sha256((out / s).read_bytes()).hexdigest(),
            }
            for s in shard_names
        ],
        "filters": {},
        "recordings": [
            {"id": k, "location": v, "entries": sum(r["recording"] == k for r in rows)}
            for k, v in sorted(locations.items())
        ],
        "seed": params.seed,
        "created_by": f"aria2mesh {__version__}",
        "created_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }
    write_json(out / "dataset.json", doc, sort_keys=True)
    return doc
