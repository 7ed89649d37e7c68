"""The scene directory that ``aria2mesh build`` consumes (format ``hug.scene_source`` v1).

``SCENE_DIR/scene.json`` lists the objects of one tabletop scene; each object comes either from a
mesh file (any format trimesh reads) or from the scene's RGB-D views (TSDF reconstruction of the
pixels labelled with its ``mask_id``). Paths are relative to the scene directory.
See docs/formats.md for the full schema.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from aria2mesh.errors import InputError
from aria2mesh.io.headers import read_json

FORMAT, VERSION = "hug.scene_source", 1
CATEGORIES = ("cylindrical", "spheroidal", "prismatic", "appendaged", "amorphous")
SIZES = ("small", "medium", "large")


@dataclass(frozen=True)
class ViewSpec:
    """One RGB-D view: depth PNG (uint16, ``depth_scale`` metres per unit, 0 = invalid), an
    object-id mask PNG, OpenCV intrinsics K and the camera pose T_world_camera."""

    rgb: Path | None
    depth: Path
    mask: Path
    K: np.ndarray
    T_world_camera: np.ndarray
    depth_scale: float = 0.001


@dataclass(frozen=True)
class ObjectSpec:
    name: str
    category: str
    size: str
    mass_kg: float
    mesh: Path | None = None
    scale: float = 1.0
    T_source: np.ndarray = field(default_factory=lambda: np.eye(4))  # source mesh -> world
    mask_id: int | None = None
    xy: tuple[float, float] | None = None
    repair: bool = False


@dataclass(frozen=True)
class SceneSource:
    path: Path
    name: str
    objects: list[ObjectSpec]
    views: list[ViewSpec]
    gravity: np.ndarray | None


def _matrix(value: object, shape: tuple[int, int], where: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        arr = np.full(1, np.nan)
    if arr.shape != shape or not np.isfinite(arr).all():
        raise InputError(f"{where}: expected a finite {shape[0]}x{shape[1]} matrix")
    return arr


NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,127}")


def plain_name(value: object, where: str) -> str:
    """A scene or object name that is safe as one path component: letters, digits, '.', '_' and
    '-', starting with a letter or digit, at most 128 characters (never '..', '/' or absolute)."""
    if not isinstance(value, str) or not NAME.fullmatch(value):
        raise InputError(
            f"{where}: expected a plain name (letters, digits, '.', '_', '-'; "
            f"starting with a letter or digit), got {value!r}"
        )
    return value


def _entries(data: dict, key: str, path: Path) -> list[dict]:
    """``data[key]``, a list of JSON objects (absent: empty)."""
    entries = data.get(key, [])
    if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
        raise InputError(f"{path}: {key}: expected a list of objects, got {type(entries).__name__}")
    return entries


def _positive(entry: dict, key: str, default: float, where: str) -> float:
    """``entry[key]``, a finite positive number (absent: ``default``)."""
    value = entry.get(key, default)
    if (
        isinstance(value, bool)
        or not isinstance(value, int | float)
        or not (math.isfinite(value) and value > 0)
    ):
        raise InputError(f"{where}.{key}: expected a positive number, got {value!r}")
    return float(value)


def _file(scene_dir: Path, entry: dict, key: str, where: str) -> Path:
    """``entry[key]``, a file name (relative to the scene folder, or absolute)."""
    value = entry.get(key)
    if not isinstance(value, str) or not value:
        raise InputError(f"{where}.{key}: expected a file name, got {value!r}")
    return scene_dir / value


def read_scene_source(scene_dir: Path) -> SceneSource:
    """Parse and validate ``scene.json``; errors name the file and the field."""
    path = scene_dir / "scene.json"
    data = read_json(path, FORMAT, VERSION, f"expected a {FORMAT} scene description")
    views = []
    for i, v in enumerate(_entries(data, "views", path)):
        where = f"{path}: views[{i}]"
        try:
            views.append(
                ViewSpec(
                    rgb=_file(scene_dir, v, "rgb", where) if v.get("rgb") else None,
                    depth=_file(scene_dir, v, "depth", where),
                    mask=_file(scene_dir, v, "mask", where),
                    K=_matrix(v["K"], (3, 3), f"{where}.K"),
                    T_world_camera=_matrix(v["T_world_camera"], (4, 4), f"{where}.T_world_camera"),
                    depth_scale=_positive(v, "depth_scale", 0.001, where),
                )
            )
        except KeyError as exc:
            raise InputError(f"{where}: missing field {exc}") from None
    objects, names = [], set()
    for i, o in enumerate(_entries(data, "objects", path)):
        where = f"{path}: objects[{i}]"
        name = plain_name(o.get("name"), f"{where}.name")
        if name in names:
            raise InputError(f"{where}.name: {name!r} is not unique in the scene")
        names.add(name)
        if o.get("category") not in CATEGORIES:
            raise InputError(
                f"{where}.category: expected one of {', '.join(CATEGORIES)}, got {o.get('category')!r}"
            )
        if o.get("size") not in SIZES:
            raise InputError(f"{where}.size: expected one of {', '.join(SIZES)}, got {o.get('size')!r}")
        mass = o.get("mass_g")
        if not isinstance(mass, int | float) or not mass > 0:
            raise InputError(f"{where}.mass_g: expected a positive mass in grams, got {mass!r}")
        has_mesh, has_views = "mesh" in o, "mask_id" in o
        if has_mesh == has_views and not (has_mesh and views):
            raise InputError(f"{where}: give either 'mesh' or 'mask_id' (reconstruct from the views)")
        if has_views and not views:
            raise InputError(f"{where}.mask_id: the scene has no views to reconstruct from")
        if has_views and (isinstance(o["mask_id"], bool) or not isinstance(o["mask_id"], int)):
            raise InputError(f"{where}.mask_id: expected an integer label, got {o['mask_id']!r}")
        xy = o.get("xy")
        if xy is not None and not (
            isinstance(xy, list)
            and len(xy) == 2
            and all(isinstance(c, int | float) and not isinstance(c, bool) and math.isfinite(c) for c in xy)
        ):
            raise InputError(f"{where}.xy: expected [x, y] in metres, got {xy!r}")
        if not isinstance(o.get("repair", False), bool):
            raise InputError(f"{where}.repair: expected true or false, got {o.get('repair')!r}")
        objects.append(
            ObjectSpec(
                name=name,
                category=o["category"],
                size=o["size"],
                mass_kg=float(mass) / 1000.0,
                mesh=_file(scene_dir, o, "mesh", where) if has_mesh else None,
                scale=_positive(o, "scale", 1.0, where),
                T_source=_matrix(o.get("T_world_object", np.eye(4)), (4, 4), f"{where}.T_world_object"),
                mask_id=int(o["mask_id"]) if has_views else None,
                xy=tuple(xy) if xy is not None else None,
                repair=o.get("repair", False),
            )
        )
    if not objects:
        raise InputError(f"{path}: no objects listed")
    gravity = None
    if "gravity" in data:
        try:
            gravity = np.asarray(data["gravity"], float)
        except (TypeError, ValueError):
            gravity = np.full(1, np.nan)
        if gravity.shape != (3,) or not np.isfinite(gravity).all() or np.linalg.norm(gravity) < 1e-9:
            raise InputError(
                f"{path}: gravity: expected 3 finite numbers, not all zero, got {data['gravity']!r}"
            )
    name = plain_name(data.get("name", scene_dir.name), f"{path}: name")
    return SceneSource(scene_dir, name, objects, views, gravity)


def write_scene_source(
    scene_dir: Path,
    name: str,
    objects: list[dict],
    views: list[dict] | None = None,
    gravity: list[float] | None = None,
) -> Path:
    """Write ``scene.json`` (objects and views as the JSON dicts of the schema)."""
    from aria2mesh.io.atomic import write_json

    doc: dict = {"format": FORMAT, "version": VERSION, "name": name, "objects": objects}
    if views:
        doc["views"] = views
    if gravity is not None:
        doc["gravity"] = gravity
    path = scene_dir / "scene.json"
    write_json(path, doc)
    return path
