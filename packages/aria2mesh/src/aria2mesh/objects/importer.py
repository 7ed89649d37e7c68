"""Importing existing object sets (MJCF, URDF or bare meshes) as scene directories.

An object is a folder holding MJCF/URDF files and meshes, or a single mesh file. Visual meshes
are the ones referenced by MJCF geoms that are not collision geoms (class names containing
"col", names containing "contact") or by URDF ``<visual>`` elements; with no description, every
mesh file that does not look like a collision piece. Several visual meshes are merged and marked
for repair (alpha wrapping closes their union). The size bin comes from the measured extents, the
category from a small name table (``amorphous`` when unknown) and the mass from a uniform
500 kg/m^3, since these sets rarely carry real masses.
"""

from __future__ import annotations

import importlib.util
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from aria2mesh.errors import InputError
from aria2mesh.io.atomic import atomic_path
from aria2mesh.io.scene_source import write_scene_source
from aria2mesh.mesh.load import load_mesh
from aria2mesh.objects.synth import size_bin

MESH_SUFFIXES = {".stl", ".obj", ".ply", ".off", ".glb", ".gltf", ".dae"}
DENSITY_KG_M3 = 500.0
_COLLISION_NAME = re.compile(r"(contact|collision|_col\b|^col_|hull)", re.IGNORECASE)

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


def _visual_meshes_from_xml(folder: Path) -> list[Path]:
    files: list[Path] = []
    for xml_file in sorted(folder.glob("*.xml")) + sorted(folder.glob("*.urdf")):
        try:
            root = ET.parse(xml_file).getroot()
        except ET.ParseError:
            continue
        mesh_files = {m.get("name"): m.get("file") for m in root.iter("mesh") if m.get("file")}
        for geom in root.iter("geom"):
            cls, name = geom.get("class", ""), geom.get("name", "")
            if geom.get("mesh") and "col" not in cls and not _COLLISION_NAME.search(name):
                files.append(folder / Path(mesh_files.get(geom.get("mesh"), "")).name)
        for visual in root.iter("visual"):
            for m in visual.iter("mesh"):
                files.append(folder / Path(m.get("filename", "")).name)
        # MJCF assets without any geom in this file: keep the non-collision ones.
        if not any(True for _ in root.iter("geom")) and not any(True for _ in root.iter("visual")):
            files += [
                folder / Path(f).name for n, f in mesh_files.items() if not _COLLISION_NAME.search(n or f)
            ]
    seen, out = set(), []
    for f in files:
        if f.suffix.lower() in MESH_SUFFIXES and f.is_file() and f not in seen:
            seen.add(f)
            out.append(f)
    return out


def find_objects(root: Path) -> list[tuple[str, list[Path]]]:
    """(name, visual mesh files) for every object under ``root``."""
    if root.is_file():
        return [(root.stem, [root])]
    found = []
    for folder in sorted(p for p in [root, *root.rglob("*")] if p.is_dir()):
        meshes = _visual_meshes_from_xml(folder)
        if not meshes and not any(folder.glob("*.xml")) and not any(folder.glob("*.urdf")):
            direct = sorted(p for p in folder.iterdir() if p.suffix.lower() in MESH_SUFFIXES)
            meshes = [p for p in direct if not _COLLISION_NAME.search(p.stem)]
            if meshes and folder == root:  # a folder of loose meshes: one object per file
                found += [(p.stem, [p]) for p in meshes]
                continue
        if meshes:
            found.append((folder.name, meshes))
    return found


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


def import_objects(root: Path, work_dir: Path) -> list[ImportedObject]:
    """Measure every object; merged multi-part meshes are written under ``work_dir``."""
    objects, taken = [], set()
    for found_name, files in find_objects(root):
        name = _unique(_plain(found_name), taken)
        parts = [load_mesh(f) for f in files]
        if len(parts) == 1:
            mesh, path = parts[0], files[0]
        else:
            mesh = trimesh.util.concatenate(parts)
            path = work_dir / "merged" / f"{name}.obj"
            path.parent.mkdir(parents=True, exist_ok=True)
            with atomic_path(path) as tmp:
                mesh.export(tmp, file_type="obj")
        volume = (
            float(mesh.volume) if mesh.is_watertight and mesh.volume > 0 else 0.8 * mesh.convex_hull.volume
        )
        mass_g = float(np.clip(DENSITY_KG_M3 * volume * 1000.0, 20.0, 1500.0))
        objects.append(
            ImportedObject(
                name,
                category_for(name),
                size_bin(float(mesh.extents.max())),
                round(mass_g, 1),
                path.resolve(),
                repair=len(parts) > 1,
            )
        )
    if not objects:
        raise InputError(f"{root}: no objects found (expected MJCF/URDF folders or mesh files)")
    return objects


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
