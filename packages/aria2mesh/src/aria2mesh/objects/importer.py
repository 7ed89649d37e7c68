"""Importing existing object sets (MJCF, URDF or bare meshes) as scene directories; the meshes
of one description are read by ``objects/visuals.py``.

What counts as one object, in this order:

1. **An MJCF model file** (root ``<mujoco>``, not pulled into another by ``<include>``), read by
   MuJoCo itself, so mesh paths (``meshdir``, ``assetdir``, relative to the model file),
   ``scale``, ``.msh`` meshes, defaults and body and geom poses mean what they mean to MuJoCo.
   Its visual meshes are the mesh geoms that collide with nothing (``contype`` and
   ``conaffinity`` 0), else those whose names do not look like collision pieces.
2. **A URDF file** (root ``<robot>``): every link's ``<visual>`` (mesh with ``scale``, box,
   cylinder, sphere) placed by its ``origin`` and the joints' origins at zero;
   ``package://`` paths are looked up next to the file and in the folders above it.
3. **A folder of MJCF fragments** (``<mujocoinclude>``, as MyoSuite's object set ships them): the
   meshes of its non-collision geoms (class names containing "col", names containing "contact").
4. Only where a tree has no description at all: **each mesh file** that does not look like a
   collision piece.

Several visual meshes are merged and marked for repair (alpha wrapping closes their union).
Names are made plain and unique. The size bin comes from the measured extents, the category from
a small name table (``amorphous`` when unknown) and the mass from a uniform 500 kg/m^3, since
these sets rarely carry real masses; implausible sizes are warned about
(``mesh.plausibility``), and a description that cannot be read is skipped with its reason.
"""

from __future__ import annotations

import importlib.util
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh

from aria2mesh.errors import InputError
from aria2mesh.io.atomic import atomic_path
from aria2mesh.io.scene_source import write_scene_source
from aria2mesh.mesh.load import load_mesh
from aria2mesh.mesh.plausibility import plausibility_warnings
from aria2mesh.objects.synth import size_bin
from aria2mesh.objects.visuals import COLLISION_NAME, mjcf_visual_parts, urdf_visual_parts

MESH_SUFFIXES = {".stl", ".obj", ".ply", ".off", ".glb", ".gltf", ".dae"}
DENSITY_KG_M3 = 500.0

# Everyday object names -> category (shape class used by the benchmark's tables).
CATEGORY_BY_NAME = {
    "cylindrical": (
        "cylinder",
        "can",
        "bottle",
        "waterbottle",
        "flashlight",
        "toothpaste",
        "flute",
        "cup",
        "glass",
        "candle",
        "marker",
        "pen",
    ),
    "spheroidal": ("sphere", "ball", "apple", "orange", "lightbulb", "fruit", "lemon", "egg"),
    "prismatic": (
        "cube",
        "box",
        "phone",
        "stapler",
        "alarmclock",
        "book",
        "pyramid",
        "stamp",
        "camera",
        "mouse",
        "bar",
    ),
    "appendaged": (
        "mug",
        "coffeemug",
        "teapot",
        "hammer",
        "knife",
        "scissors",
        "toothbrush",
        "wineglass",
        "binoculars",
        "pan",
        "brush",
        "eyeglasses",
        "headphones",
    ),
}


@dataclass(frozen=True)
class ImportedObject:
    name: str
    category: str
    size: str
    mass_g: float
    mesh: Path
    repair: bool


def category_for(name: str) -> str:
    key = re.sub(r"(small|medium|large|\d+)$", "", name.lower())
    for category, names in CATEGORY_BY_NAME.items():
        if key in names:
            return category
    return "amorphous"


def resolve_source(text: str) -> Path:
    """A folder or file path, or the name of an installed Python package holding objects."""
    path = Path(text)
    if path.exists():
        return path
    spec = importlib.util.find_spec(text) if re.fullmatch(r"[\w.]+", text) else None
    if spec is not None and spec.submodule_search_locations:
        return Path(next(iter(spec.submodule_search_locations)))
    raise InputError(f"{text}: no such file, folder or installed package")


def _visual_meshes_from_fragments(folder: Path) -> list[Path]:
    """The visual mesh files that a folder's ``<mujocoinclude>`` fragments reference."""
    files: list[Path] = []
    for xml_file in sorted(folder.glob("*.xml")):
        try:
            root = ET.parse(xml_file).getroot()
        except ET.ParseError:
            continue
        mesh_files = {m.get("name"): file for m in root.iter("mesh") if (file := m.get("file"))}
        for geom in root.iter("geom"):
            cls, name = geom.get("class", ""), geom.get("name", "")
            if geom.get("mesh") and "col" not in cls and not COLLISION_NAME.search(name):
                files.append(folder / Path(mesh_files.get(geom.get("mesh"), "")).name)
        # MJCF assets without any geom in this file: keep the non-collision ones.
        if not any(True for _ in root.iter("geom")):
            files += [
                folder / Path(f).name for n, f in mesh_files.items() if not COLLISION_NAME.search(n or f)
            ]
    seen, out = set(), []
    for f in files:
        if f.suffix.lower() in MESH_SUFFIXES and f.is_file() and f not in seen:
            seen.add(f)
            out.append(f)
    return out


@dataclass(frozen=True)
class Found:
    """One object found in a collection, before it is measured."""

    name: str
    kind: str  # "mjcf", "urdf", "fragments" or "mesh"
    source: Path  # the description file, the fragments' folder or the mesh file
    files: tuple[Path, ...] = ()  # fragments and loose meshes: the visual mesh files


def _root_tag(path: Path) -> str | None:
    try:
        return ET.parse(path).getroot().tag
    except (ET.ParseError, OSError):
        return None


def find_objects(root: Path) -> list[Found]:
    """Every object under ``root`` (a collection folder, one description or one mesh file)."""
    if root.is_file():
        kind = {"mujoco": "mjcf", "robot": "urdf"}.get(_root_tag(root) or "")
        if kind is not None:
            return [Found(root.stem, kind, root)]
        if root.suffix.lower() in MESH_SUFFIXES:
            return [Found(root.stem, "mesh", root, (root,))]
        raise InputError(
            f"{root}: expected an MJCF model, a URDF or a mesh file ({', '.join(sorted(MESH_SUFFIXES))})"
        )
    described = sorted(p for p in root.rglob("*") if p.suffix.lower() in (".xml", ".urdf") and p.is_file())
    tags = {p: _root_tag(p) for p in described}
    included = set()
    for p, tag in tags.items():
        if tag == "mujoco":
            for element in ET.parse(p).getroot().iter("include"):
                included.add((p.parent / element.get("file", "")).resolve())
    found = [
        Found(p.stem, "mjcf" if tag == "mujoco" else "urdf", p)
        for p, tag in tags.items()
        if (tag == "robot") or (tag == "mujoco" and p.resolve() not in included)
    ]
    for folder in sorted({p.parent for p, tag in tags.items() if tag == "mujocoinclude"}):
        meshes = _visual_meshes_from_fragments(folder)
        if meshes:
            found.append(Found(folder.name, "fragments", folder, tuple(meshes)))
    if found or any(tag is not None for tag in tags.values()):
        return found
    for folder in sorted(p for p in [root, *root.rglob("*")] if p.is_dir()):  # no description anywhere
        meshes = [
            p
            for p in sorted(folder.iterdir())
            if p.suffix.lower() in MESH_SUFFIXES and p.is_file() and not COLLISION_NAME.search(p.stem)
        ]
        if meshes and folder == root:  # a folder of loose meshes: one object per file
            found += [Found(p.stem, "mesh", p, (p,)) for p in meshes]
        elif meshes:
            found.append(Found(folder.name, "mesh", folder, tuple(meshes)))
    return found


def visual_parts(found: Found) -> list[trimesh.Trimesh]:
    """The object's visual meshes, in one frame, metres."""
    if found.kind == "mjcf":
        return mjcf_visual_parts(found.source)
    if found.kind == "urdf":
        return urdf_visual_parts(found.source)
    return [load_mesh(f) for f in found.files]


def _plain(name: str) -> str:
    """A folder or file name as a plain object name (``io.scene_source.plain_name``)."""
    plain = re.sub(r"[^A-Za-z0-9._-]+", "_", name).lstrip("._-")[:120]
    return plain or "object"


def _unique(name: str, taken: set[str]) -> str:
    candidate, k = name, 1
    while candidate in taken:
        candidate, k = f"{name}_{k}", k + 1
    taken.add(candidate)
    return candidate


@dataclass
class ImportResult:
    objects: list[ImportedObject] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)  # "<source>: <reason>" per unreadable object
    warnings: list[str] = field(default_factory=list)  # implausible sizes (mesh.plausibility)


def import_collection(root: Path, work_dir: Path) -> ImportResult:
    """Measure every object of ``root``; meshes that had to be transformed or merged are written
    under ``work_dir/merged``. An object that cannot be read is skipped with its reason."""
    result, taken = ImportResult(), set()
    for found in find_objects(root):
        try:
            parts = visual_parts(found)
        except InputError as exc:
            result.skipped.append(str(exc))
            continue
        name = _unique(_plain(found.name), taken)
        if found.kind in ("fragments", "mesh") and len(parts) == 1:
            mesh, path = parts[0], found.files[0]  # referenced in place
        else:
            mesh = trimesh.util.concatenate(parts) if len(parts) > 1 else parts[0]
            assert isinstance(mesh, trimesh.Trimesh)  # meshes concatenate into a mesh
            path = work_dir / "merged" / f"{name}.obj"
            path.parent.mkdir(parents=True, exist_ok=True)
            with atomic_path(path) as tmp:
                mesh.export(tmp, file_type="obj")
        volume = (
            float(mesh.volume) if mesh.is_watertight and mesh.volume > 0 else 0.8 * mesh.convex_hull.volume
        )
        mass_g = float(np.clip(DENSITY_KG_M3 * volume * 1000.0, 20.0, 1500.0))
        size = size_bin(float(mesh.extents.max()))
        result.warnings += plausibility_warnings(name, mesh.extents, size, mass_g / 1000, volume)
        result.objects.append(
            ImportedObject(
                name, category_for(name), size, round(mass_g, 1), path.resolve(), repair=len(parts) > 1
            )
        )
    if not result.objects:
        why = f"; skipped: {result.skipped[0]}" if result.skipped else ""
        raise InputError(
            f"{root}: no objects found (expected MJCF/URDF files, object folders or meshes){why}"
        )
    return result


def import_objects(root: Path, work_dir: Path) -> list[ImportedObject]:
    """The objects of :func:`import_collection` (skips and warnings dropped)."""
    return import_collection(root, work_dir).objects


def write_import_scenes(objects: list[ImportedObject], out: Path, per_scene: int) -> list[Path]:
    dirs = []
    for start in range(0, len(objects), per_scene):
        scene_dir = out / f"imported_{start // per_scene:03d}"
        entries = [
            {
                "name": o.name,
                "category": o.category,
                "size": o.size,
                "mass_g": o.mass_g,
                "mesh": str(o.mesh),
                **({"repair": True} if o.repair else {}),
            }
            for o in objects[start : start + per_scene]
        ]
        write_scene_source(scene_dir, scene_dir.name, entries)
        dirs.append(scene_dir)
    return dirs
