"""Building one object asset and one scene: the stages of ``aria2mesh build``.

Per object: load and clean the mesh (or reconstruct it from RGB-D views), bring gravity to -z,
make it watertight, put it in a stable resting pose, decompose it with CoACD (cached by content
hash), compute mass properties, export visual mesh, collision parts, object.xml, object.urdf and
meta.json, and drop it on a table in MuJoCo as a check. Every object is written to a temporary
folder and renamed into place, so a failed object never leaves a half-written asset; an object
whose inputs and parameters are unchanged is not rebuilt.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh

from aria2mesh import __version__
from aria2mesh.assets.appearance import mesh_appearance
from aria2mesh.assets.mjcf import RigidObject, object_mjcf, object_urdf, scene_mjcf
from aria2mesh.assets.simcheck import drop_on_table
from aria2mesh.errors import InputError
from aria2mesh.io.atomic import atomic_dir, atomic_path, write_json
from aria2mesh.io.scene_source import ObjectSpec, SceneSource
from aria2mesh.mesh.align import gravity_alignment, resting_pose
from aria2mesh.mesh.decompose import CoacdParams, decompose
from aria2mesh.mesh.load import NonManifoldMesh, clean_mesh, load_mesh
from aria2mesh.mesh.plausibility import plausibility_warnings
from aria2mesh.mesh.watertight import WrapParams, check_volume, make_watertight

ASSET_FORMAT, SCENE_FORMAT, VERSION = "hug.object_asset", "hug.scene", 1


@dataclass(frozen=True)
class BuildParams:
    wrap: WrapParams = field(default_factory=WrapParams)
    coacd: CoacdParams = field(default_factory=CoacdParams)
    tsdf_voxel_m: float = 0.002
    sim_check: bool = True
    strict: bool = False  # an implausible object (mesh.plausibility) fails instead of building
    # "never": only objects whose scene.json says "repair": true are alpha-wrapped; "auto": also
    # those whose mesh fails the checks (non-manifold), recorded in meta.json; "always": all.
    repair: str = "never"

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


def part_files(count: int) -> list[str]:
    """Collision part file names inside an object folder."""
    return [f"collision/part_{i:02d}.stl" for i in range(count)]


def sha256_file(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _source_fingerprint(spec: ObjectSpec, scene: SceneSource, params: BuildParams) -> str:
    """Everything the built asset depends on, hashed: inputs, labels and parameters."""
    h = hashlib.sha256()
    files = [spec.mesh] if spec.mesh is not None else [p for v in scene.views for p in (v.depth, v.mask)]
    for f in files:
        h.update(sha256_file(f).encode() if f.is_file() else b"missing")
    labels = dataclasses.asdict(spec) | {"mesh": str(spec.mesh), "T_source": spec.T_source.tolist()}
    h.update(json.dumps(labels, sort_keys=True, default=str).encode())
    # strict changes no output; repair "auto" changes only the objects that fail the checks,
    # which never reach the cache otherwise (build_object keeps their builds apart)
    built_by = {
        k: v for k, v in params.as_dict().items() if k != "strict" and not (k == "repair" and v != "always")
    }
    h.update(json.dumps(built_by, sort_keys=True).encode())
    h.update(json.dumps(None if scene.gravity is None else scene.gravity.tolist()).encode())
    if spec.mask_id is not None:  # the cameras matter for reconstruction and refinement
        h.update(
            json.dumps(
                [[v.K.tolist(), v.T_world_camera.tolist(), v.depth_scale] for v in scene.views]
            ).encode()
        )
    return h.hexdigest()


def source_mesh(spec: ObjectSpec, scene: SceneSource, params: BuildParams) -> trimesh.Trimesh:
    """The object's mesh in the world frame of the scene (metres)."""
    if spec.mesh is None:
        from aria2mesh.mesh.tsdf import reconstruct_object

        assert spec.mask_id is not None  # read_scene_source: an object has a mesh or a mask_id
        return reconstruct_object(scene.views, spec.mask_id, spec.name, params.tsdf_voxel_m)
    mesh = load_mesh(spec.mesh)
    if not spec.repair:
        mesh = clean_mesh(mesh, str(spec.mesh))
    mesh.apply_scale(spec.scale)
    mesh.apply_transform(spec.T_source)
    if spec.mask_id is not None and scene.views:  # refine scale and pose against the observed depth
        from aria2mesh.mesh.icp import icp_similarity
        from aria2mesh.mesh.tsdf import load_view, object_points

        observed = object_points([load_view(v) for v in scene.views], spec.mask_id)
        if len(observed) < 50:
            raise InputError(
                f"{spec.name}: mask {spec.mask_id} is empty in every view; cannot refine the mesh"
            )
        transform, _ = icp_similarity(mesh, observed)
        mesh.apply_transform(transform)
    return mesh


def scene_gravity(scene: SceneSource, spec: ObjectSpec) -> np.ndarray | None:
    """The given gravity, else the normal of the table plane fitted in the views, else None."""
    if scene.gravity is not None or not scene.views or spec.mask_id is None:
        return scene.gravity
    from aria2mesh.mesh.tsdf import load_view, object_points, table_plane

    views = [load_view(v) for v in scene.views]
    pts = object_points(views, spec.mask_id)
    if len(pts) == 0:
        return None
    normal, _ = table_plane(views, np.median(pts, 0), 0.3)
    return -normal


def build_object(
    spec: ObjectSpec, scene: SceneSource, out_dir: Path, params: BuildParams, cache_dir: Path | None
) -> dict:
    """Build ``out_dir/<name>/`` and return its meta.json content."""
    final = out_dir / spec.name
    fingerprint = _source_fingerprint(spec, scene, params)
    meta_path = final / "meta.json"
    if meta_path.is_file():
        old = json.loads(meta_path.read_text())
        auto_repaired = str(old.get("repaired") or "").startswith("--repair auto")
        if old.get("fingerprint") == fingerprint and (params.repair == "auto" or not auto_repaired):
            return old | {"cached": True}

    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    repaired = None  # why --repair alpha-wrapped an object its scene.json does not mark
    if params.repair == "always" and not spec.repair:
        spec, repaired = dataclasses.replace(spec, repair=True), "--repair always"
    try:
        mesh = source_mesh(spec, scene, params)
    except NonManifoldMesh as exc:
        if params.repair != "auto":
            raise
        spec, repaired = dataclasses.replace(spec, repair=True), f"--repair auto: {exc}"
        mesh = source_mesh(spec, scene, params)
    appearance = mesh_appearance(mesh, spec.name)
    gravity = scene_gravity(scene, spec)
    if gravity is not None:
        mesh.apply_transform(gravity_alignment(gravity))
    input_volume = float(mesh.volume) if mesh.is_watertight else None
    timings["load"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    solid, method = make_watertight(mesh, spec.name, params.wrap, force_wrap=spec.repair)
    volume = check_volume(solid, spec.name)
    timings["wrap"] = time.perf_counter() - t0

    warnings = plausibility_warnings(spec.name, solid.extents, spec.size, spec.mass_kg, volume)
    if warnings and params.strict:
        raise InputError(warnings[0] + " (strict)")

    t0 = time.perf_counter()
    world_centre = solid.center_mass
    pose = resting_pose(solid)
    solid.apply_transform(pose)
    timings["align"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    parts, cached = decompose(solid, params.coacd, cache_dir)
    timings["coacd"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    props = solid.copy()
    props.density = spec.mass_kg / volume
    obj = RigidObject(
        spec.name,
        "visual.obj",
        part_files(len(parts)),
        spec.mass_kg,
        np.asarray(props.center_mass),
        np.asarray(props.moment_inertia),
    )
    with atomic_dir(final) as tmp:  # replaces a previous build only once this one is complete
        (tmp / "collision").mkdir()
        solid.export(tmp / obj.visual_file)
        for part, file in zip(parts, obj.part_files, strict=True):
            part.export(tmp / file)
        (tmp / "object.xml").write_text(object_mjcf(obj))
        (tmp / "object.urdf").write_text(object_urdf(obj))
        timings["export"] = time.perf_counter() - t0
        settle = None
        if params.sim_check:
            t0 = time.perf_counter()
            result = drop_on_table(tmp / "object.xml")
            timings["sim_check"] = time.perf_counter() - t0
            settle = dataclasses.asdict(result) | {"ok": result.ok}
        meta = {
            "format": ASSET_FORMAT,
            "version": VERSION,
            "name": spec.name,
            "category": spec.category,
            "size": spec.size,
            "mass_kg": spec.mass_kg,
            "volume_m3": volume,
            "input_volume_m3": input_volume,
            "extents_m": solid.extents.tolist(),
            "watertight": True,
            "watertight_method": method,
            "parts": len(parts),
            "com_m": obj.com.tolist(),
            "inertia_kgm2": obj.inertia.tolist(),
            "T_world_object_source": _placement(world_centre, pose).tolist(),
            "appearance": appearance.to_json(),
            "warnings": warnings,
            "repaired": repaired,
            "source": str(spec.mesh) if spec.mesh else f"views of {scene.path.name}, mask {spec.mask_id}",
            "parameters": params.as_dict(),
            "timings_s": timings,
            "coacd_cached": cached,
            "settle": settle,
            "fingerprint": fingerprint,
            "created_by": f"aria2mesh {__version__}",
            "files": {
                f: sha256_file(tmp / f) for f in ["visual.obj", "object.xml", "object.urdf", *obj.part_files]
            },
        }
        (tmp / "meta.json").write_text(json.dumps(meta, indent=2))  # written last: marks completion
    return meta | {"cached": False}


def _placement(world_centre: np.ndarray, pose: np.ndarray) -> np.ndarray:
    """Where the built object sat in the source frame: its resting pose inverted, at the source's
    centre-of-mass position in x and y (z on the table)."""
    t = np.linalg.inv(pose)
    t[:2, 3] = world_centre[:2]
    t[2, 3] = 0.0
    return t


def grid_positions(count: int, spacing: float = 0.25) -> list[np.ndarray]:
    """Object positions on the table (z = 0) in a centred grid."""
    if count == 0:
        return []
    cols = int(np.ceil(np.sqrt(count)))
    rows = int(np.ceil(count / cols))
    return [
        np.array([(c - (cols - 1) / 2) * spacing, (r - (rows - 1) / 2) * spacing, 0.0])
        for r in range(rows)
        for c in range(cols)
    ][:count]


def write_scene(scene: SceneSource, out: Path, metas: list[dict]) -> None:
    """scene.xml (table + every object that built) and scene.json (format hug.scene)."""
    built = [m for m in metas if "error" not in m]
    specs = {s.name: s for s in scene.objects}
    grid = grid_positions(len(built))
    placed, entries = [], []
    for meta, cell in zip(built, grid, strict=True):
        spec = specs[meta["name"]]
        pos = np.array([*spec.xy, 0.0]) if spec.xy is not None else cell
        obj = RigidObject(
            meta["name"],
            "visual.obj",
            part_files(meta["parts"]),
            meta["mass_kg"],
            np.array(meta["com_m"]),
            np.array(meta["inertia_kgm2"]),
        )
        placed.append((obj, f"objects/{meta['name']}/", pos))
        pose = np.eye(4)
        pose[:3, 3] = pos
        entries.append(
            {
                "name": meta["name"],
                "asset": f"objects/{meta['name']}",
                "T_world_object": pose.tolist(),
                "category": meta["category"],
                "size": meta["size"],
            }
        )
    with atomic_path(out / "scene.xml") as tmp:
        tmp.write_text(scene_mjcf(scene.name, placed))
    doc = {
        "format": SCENE_FORMAT,
        "version": VERSION,
        "name": scene.name,
        "table": {"size_m": [2 * v for v in (0.6, 0.4, 0.02)], "top_z_m": 0.0},
        "objects": entries,
        "failed": [{"name": m["name"], "error": m["error"]} for m in metas if "error" in m],
        "created_by": f"aria2mesh {__version__}",
    }
    write_json(out / "scene.json", doc)


def safe_build(
    spec: ObjectSpec, scene: SceneSource, out_dir: Path, params: BuildParams, cache_dir: Path | None
) -> dict:
    """build_object, with input errors turned into an error record for this object only."""
    try:
        return build_object(spec, scene, out_dir, params, cache_dir)
    except InputError as exc:
        return {"name": spec.name, "error": str(exc)}
