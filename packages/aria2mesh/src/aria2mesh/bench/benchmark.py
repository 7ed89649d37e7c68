"""A benchmark folder (format hug.bench v1): objects with splits, views with clicks, oracle grasps.

``aria2mesh bench build`` reads built scenes (``aria2mesh build`` output), assigns each object to
val or test (seeded, stratified by category x size), bakes the simulation hand, renders each scene
from a few cameras with one click pixel per visible object (the mask pixel farthest from the mask
border), and synthesises 10 physics-verified oracle grasps per object (or takes recorded human
grasps from a grasps file). Oracle grasps are stored in the bench world frame, i.e. the frame of
the object's scene (``T_world_object`` from scene.json).
"""

from __future__ import annotations

import json
import multiprocessing
import shutil
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict
from pathlib import Path

import numpy as np
import trimesh
from scipy import ndimage
from tqdm import tqdm

from aria2mesh import __version__
from aria2mesh.bench.oracle import synthesise
from aria2mesh.bench.protocol import GraspSim, ProtocolParams
from aria2mesh.errors import InputError
from aria2mesh.io.atomic import atomic_path, write_json
from aria2mesh.io.canonical_hand import load_canonical_hand
from aria2mesh.io.grasps import Grasps, write_grasps
from aria2mesh.io.headers import read_json
from aria2mesh.io.rgbd_frame import write_rgbd_frame
from aria2mesh.paths import contained
from aria2mesh.sim.hand import bake_hand
from aria2mesh.sim.lbs import pose_hand
from aria2mesh.sim.views import ring_cameras

BENCH_FORMAT, VERSION = "hug.bench", 1


def collect_objects(asset_roots: list[Path]) -> list[dict]:
    """Built objects of every scene under the given folders (scene.json of format hug.scene)."""
    objects = []
    for root in asset_roots:
        scenes = (
            [root] if (root / "scene.json").is_file() else sorted(p.parent for p in root.glob("*/scene.json"))
        )
        if not scenes:
            raise InputError(f"{root}: no built scenes (scene.json from 'aria2mesh build') found")
        for scene_dir in scenes:
            scene = json.loads((scene_dir / "scene.json").read_text())
            if scene.get("format") != "hug.scene":
                raise InputError(f"{scene_dir / 'scene.json'}: expected format hug.scene")
            for entry in scene["objects"]:
                meta = json.loads((scene_dir / entry["asset"] / "meta.json").read_text())
                objects.append(
                    {
                        "name": entry["name"],
                        "category": meta["category"],
                        "size": meta["size"],
                        "mass_kg": meta["mass_kg"],
                        "volume_m3": meta["volume_m3"],
                        "scene": scene_dir.name,
                        "scene_dir": str(scene_dir.resolve()),
                        "asset": str((scene_dir / entry["asset"]).resolve()),
                        "T_world_object": entry["T_world_object"],
                    }
                )
    names = [o["name"] for o in objects]
    if len(set(names)) != len(names):
        raise InputError("objects: names must be unique across the benchmark's scenes")
    return objects


def assign_splits(objects: list[dict], seed: int, val_fraction: float = 2 / 3) -> None:
    """val / test per category x size cell: about 2/3 of each cell (at least one) to val, seeded.

    6 objects per cell give 4 val + 2 test; 2 give 1 + 1."""
    rng = np.random.default_rng(seed)
    cells: dict[tuple[str, str], list[dict]] = {}
    for o in sorted(objects, key=lambda o: o["name"]):
        cells.setdefault((o["category"], o["size"]), []).append(o)
    for members in cells.values():
        order = rng.permutation(len(members))
        n_val = max(1, round(val_fraction * len(members)))
        for rank, k in enumerate(order):
            members[k]["split"] = "val" if rank < n_val else "test"


def click_pixel(mask: np.ndarray) -> tuple[int, int] | None:
    """(u, v) of the mask pixel deepest inside the mask, or None for an empty mask."""
    if not mask.any():
        return None
    depth = ndimage.distance_transform_edt(mask)
    v, u = np.unravel_index(int(np.argmax(depth)), mask.shape)
    return int(u), int(v)


def render_bench_views(
    bench: Path, scenes: dict[str, Path], views_per_scene: int, size: tuple[int, int]
) -> list[dict]:
    """views/<scene>/view_XXX.npz (rgb, depth m, labels, K, T_world_camera) + clicks per object.

    Scenes are rendered dressed (``sim/dress.py``): objects in their own colours, on the
    textured table, with surroundings drawn per scene from the stated ranges."""
    import mujoco

    from aria2mesh.sim.dress import Surroundings, dress
    from aria2mesh.sim.render import SceneRenderer

    width, height = size
    records = []
    for scene_name, scene_dir in scenes.items():
        spec = mujoco.MjSpec.from_file(str(scene_dir / "scene.xml"))
        dress(spec, scene_dir, Surroundings.sample(scene_name))
        renderer = SceneRenderer(spec, width, height)
        try:
            cams = ring_cameras(
                views_per_scene,
                width,
                height,
                distance=0.75,
                elevation_deg=45.0,
                start_deg=-90.0 + 15.0 * (hash_stable(scene_name) % 8),
            )
            for k, (K, T) in enumerate(cams):
                frame = renderer.render(K, T)
                clicks = {}
                for label, name in enumerate(renderer.object_names, start=1):
                    uv = click_pixel(frame.labels == label)
                    if uv is not None and (frame.labels == label).sum() >= 50:
                        clicks[name] = list(uv)
                rel = f"views/{scene_name}/view_{k:03d}.npz"
                write_rgbd_frame(bench / rel, frame, K, T, clicks, scene=scene_name)
                records.append({"file": rel, "scene": scene_name, "clicks": clicks})
        finally:
            renderer.close()
    return records


def hash_stable(text: str) -> int:
    return int.from_bytes(text.encode()[:8].ljust(8, b"\0"), "little")


def _oracle_for_object(args: tuple) -> tuple[str, dict, dict | None]:
    obj, hand_file, sim_dir, params, count, seed = args
    hand = load_canonical_hand(hand_file)
    asset = Path(obj["asset"])  # resolved by build_bench
    sim = GraspSim(asset / "object.xml", sim_dir, hand, params)
    mesh = trimesh.load(asset / "visual.obj", force="mesh")
    assert isinstance(mesh, trimesh.Trimesh)  # force="mesh" flattens the file into one Trimesh
    mesh.apply_transform(sim.object_rest_pose)
    chosen, stats = synthesise(sim, hand, mesh, count=count, seed=seed)
    if not chosen:
        return obj["name"], stats, None
    # Simulation frame -> bench world frame.
    t = np.array(obj["T_world_object"]) @ np.linalg.inv(sim.object_rest_pose)
    pos = np.array([c.wrist_pos for c in chosen]) @ t[:3, :3].T + t[:3, 3]
    rot = t[:3, :3] @ np.array([c.wrist_rot for c in chosen])
    return (
        obj["name"],
        stats,
        {
            "pos": pos,
            "rot": rot,
            "fingers": np.array([c.fingers for c in chosen]),
            "kinds": [c.kind for c in chosen],
        },
    )


def object_asset(bench: Path, obj: dict) -> Path:
    """The asset folder of a ``bench.json`` object: ``asset`` relative to the benchmark (as
    ``--copy-assets`` writes it, checked to stay inside it), or an absolute path."""
    asset = obj.get("asset")
    if isinstance(asset, str) and Path(asset).is_absolute():
        return Path(asset)
    return contained(bench, asset, f"{Path(bench) / 'bench.json'}: objects[{obj.get('name')!r}].asset")


def copy_scenes(objects: list[dict], out: Path) -> None:
    """Copy each object's built scene (scene.json, scene.xml, objects/) to OUT/assets/<scene>/ and
    make the objects' ``asset`` relative to OUT: the benchmark then moves as one folder."""
    for scene, source in sorted({(o["scene"], Path(o["scene_dir"])) for o in objects}):
        target = out / "assets" / scene
        if target.exists():
            shutil.rmtree(target)
        shutil.copytree(source, target, ignore=shutil.ignore_patterns(".*"))
    for o in objects:
        relative = Path(o["asset"]).relative_to(Path(o["scene_dir"]))
        o["asset"] = f"assets/{o['scene']}/{relative.as_posix()}"
        o["scene_dir"] = str((out / "assets" / o["scene"]).resolve())


def build_bench(
    asset_roots: list[Path],
    hand_file: Path,
    out: Path,
    *,
    split_seed: int = 0,
    views_per_scene: int = 2,
    view_size: tuple[int, int] = (640, 480),
    oracle_count: int = 10,
    workers: int = 1,
    human_grasps: Grasps | None = None,
    copy_assets: bool = False,
    progress: bool = True,
) -> dict:
    """Write the benchmark (docs/formats.md §9) into ``out``; ``copy_assets`` copies the scenes in
    and records the objects' assets relative to ``out``, so it can be moved and published."""
    hand = load_canonical_hand(hand_file)
    if human_grasps is not None:  # grasps of another hand would score 0 % with no word
        theirs = human_grasps.hand_checksum
        if (theirs and theirs != hand.checksum) or human_grasps.side != hand.side:
            raise InputError(
                f"{hand_file}: a {hand.side} hand {hand.checksum[:12]}, but the grasps are of a "
                f"{human_grasps.side} hand {theirs[:12] or '(unnamed)'}; build with the grasps' own hand"
            )
    objects = collect_objects(asset_roots)
    assign_splits(objects, split_seed)
    out.mkdir(parents=True, exist_ok=True)
    if copy_assets:
        copy_scenes(objects, out)
    with atomic_path(out / "hand.npz") as tmp:
        tmp.write_bytes(Path(hand_file).read_bytes())
    bake_hand(hand, out / "sim_hand")
    scenes = {o["scene"]: Path(o["scene_dir"]) for o in objects}
    views = render_bench_views(out, scenes, views_per_scene, view_size)
    params = ProtocolParams()
    stats: dict[str, dict] = {}
    if human_grasps is None:
        jobs = [
            (
                {**o, "asset": str(object_asset(out, o))},
                out / "hand.npz",
                out / "sim_hand",
                params,
                oracle_count,
                split_seed,
            )
            for o in objects
        ]
        bar = tqdm(total=len(jobs), desc="oracle", unit="obj", disable=not progress)
        results = []
        if workers > 1:
            with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
                for r in pool.map(_oracle_for_object, jobs):
                    results.append(r)
                    bar.update()
        else:
            for j in jobs:
                results.append(_oracle_for_object(j))
                bar.update()
        bar.close()
        parts = []
        for name, st, g in results:
            stats[name] = st
            if g is None:
                continue
            posed = pose_hand(hand, g["rot"], g["fingers"], g["pos"])
            parts.append(
                Grasps(
                    g["pos"],
                    g["rot"],
                    g["fingers"],
                    posed.landmarks,
                    "world",
                    hand.checksum,
                    hand.side,
                    object_id=np.array([name] * len(g["pos"])),
                    view_id=np.array(g["kinds"]),
                    seed=split_seed,
                )
            )
        if not parts:
            raise InputError("oracle: no object got a single physics-verified grasp")
        oracle = Grasps.concatenate(parts)
        oracle.extra = {"source": "oracle synthesiser"}
    else:
        oracle = human_grasps
    write_grasps(oracle, out / "oracle.grasps.npz")
    doc = {
        "format": BENCH_FORMAT,
        "version": VERSION,
        "hand_checksum": hand.checksum,
        "split_seed": split_seed,
        "protocol": asdict(params),
        "objects": [{k: v for k, v in o.items() if k != "scene_dir"} for o in objects],
        "views": views,
        "oracle": {"file": "oracle.grasps.npz", "grasps": len(oracle), "stats": stats},
        "sim_hand": "sim_hand/hand.json",
        "hand": "hand.npz",
        "created_by": f"aria2mesh {__version__}",
    }
    write_json(out / "bench.json", doc, sort_keys=True)
    return doc


def read_bench(bench: Path) -> dict:
    return read_json(
        bench / "bench.json", BENCH_FORMAT, VERSION, "build the benchmark with 'aria2mesh bench build'"
    )


def bench_file(bench: Path, doc: dict, field: str) -> Path:
    """The file that ``bench.json``'s ``field`` ("hand" or "oracle") names, inside ``bench``."""
    relative = doc.get(field) if field == "hand" else (doc.get(field) or {}).get("file")
    where = f"{Path(bench) / 'bench.json'}: {field if field == 'hand' else field + '.file'}"
    return contained(bench, relative, where)
