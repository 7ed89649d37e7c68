"""A benchmark of observed objects (``hug bench --verify``): ``hug.bench`` v1 (docs/formats.md §9)
whose objects are estimates seen in the views of another benchmark.

Each estimate (``perception/observed_object.py``) is written as an object asset in the layout of
§7 that ``aria2mesh bench eval`` reads: ``visual.obj`` (the convex hull, outward-wound, in the
estimate's support frame: z up, the table top at z = 0) and ``object.xml`` (one free body whose
collision geom is that hull, at ``ObservedContact``'s density and contact). ``hug execute``
simulates the same two files in memory (``execution/verify.py``). ``bench.json`` lists them
with their pose in the source benchmark's world frame and the source object's split, category
and size; the hand, its checksum, the protocol and ``sim_hand/`` are the source benchmark's.

    OUT/
      bench.json
      hand.npz, sim_hand/        copied from the source benchmark
      objects/<name>/object.xml, visual.obj
"""

from __future__ import annotations

import re
import shutil
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hug_grasp.errors import InputError
from hug_grasp.io.atomic import write_json

SAFE_NAME = re.compile(r"[^A-Za-z0-9_.-]")


@dataclass(frozen=True)
class ObservedContact:
    """What one frame cannot tell of an object: its density, and its contact (aria2mesh's
    collision geoms', its assets' MJCF defaults)."""

    density_kg_m3: float = 500.0  # the benchmark objects' median is about 500
    friction: tuple[float, float, float] = (0.9, 0.01, 0.0001)
    solref: tuple[float, float] = (0.004, 1.0)
    solimp: tuple[float, float, float] = (0.95, 0.99, 0.001)
    margin_m: float = 0.0005


@dataclass(frozen=True)
class ObservedEntry:
    name: str  # the estimate's object id in the observed benchmark (``entry_name``)
    vertices_support: np.ndarray  # (V, 3) its convex hull's points, support frame (z = 0 the table)
    faces: np.ndarray  # (F, 3) the hull's triangles into vertices_support, wound outward
    T_world_object: np.ndarray  # (4, 4) the support frame in the source benchmark's world
    volume_m3: float
    source: dict  # the source object's bench.json entry (split, category, size)


def entry_name(prefix: str, object_name: str) -> str:
    """An object id (and folder name) from a benchmark object's name: anything but letters,
    digits, ``_``, ``.`` and ``-`` becomes ``_``, so a name from a file is never a path."""
    return SAFE_NAME.sub("_", f"{prefix}{object_name}").lstrip(".")


def object_files(
    name: str, vertices: np.ndarray, faces: np.ndarray, contact: ObservedContact | None = None
) -> dict[str, bytes]:
    """``{"object.xml": ..., "visual.obj": ...}`` of one estimate: its hull (``vertices`` and
    outward ``faces``) as an OBJ, and an
    MJCF (written with ElementTree, docs/architecture.md) of one free body whose collision geom
    is that mesh."""
    c = contact or ObservedContact()
    obj = [f"v {x:.7f} {y:.7f} {z:.7f}" for x, y, z in vertices]
    obj += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    join = lambda values: " ".join(f"{v:g}" for v in values)
    root = ET.Element("mujoco", model=name)
    ET.SubElement(root, "compiler", meshdir=".", autolimits="true")
    ET.SubElement(root, "option", timestep="0.002", cone="elliptic", impratio="10", integrator="implicitfast")
    ET.SubElement(ET.SubElement(root, "asset"), "mesh", name=name, file="visual.obj")
    body = ET.SubElement(ET.SubElement(root, "worldbody"), "body", name=name)
    ET.SubElement(body, "freejoint")
    ET.SubElement(
        body, "geom", type="mesh", mesh=name, density=f"{c.density_kg_m3:g}", condim="4",
        friction=join(c.friction), solref=join(c.solref), solimp=join(c.solimp), margin=f"{c.margin_m:g}",
    )  # fmt: skip
    ET.indent(root)
    return {"object.xml": ET.tostring(root) + b"\n", "visual.obj": ("\n".join(obj) + "\n").encode()}


def write_observed_bench(
    out: Path,
    source: Path,
    source_doc: dict,
    entries: list[ObservedEntry],
    contact: ObservedContact | None = None,
) -> Path:
    """Write the observed benchmark of ``entries`` into ``out`` (a folder it owns); returns it."""
    hand, sim_hand = Path(source) / source_doc.get("hand", "hand.npz"), Path(source) / "sim_hand"
    for path in (hand, sim_hand / "hand.json"):
        if not path.is_file():
            raise InputError(f"{path}: not found (verify simulates with the benchmark's hand)")
    out.mkdir(parents=True, exist_ok=True)
    shutil.copy2(hand, out / "hand.npz")
    shutil.copytree(sim_hand, out / "sim_hand", dirs_exist_ok=True)
    objects = []
    for e in entries:
        folder = out / "objects" / e.name
        folder.mkdir(parents=True, exist_ok=True)
        for file, data in object_files(e.name, e.vertices_support, e.faces, contact).items():
            (folder / file).write_bytes(data)
        objects.append(
            {
                "name": e.name,
                "asset": str(folder.resolve()),
                "T_world_object": np.asarray(e.T_world_object).tolist(),
                "volume_m3": e.volume_m3,
                **{key: e.source[key] for key in ("split", "category", "size")},
            }
        )
    doc = {
        "format": "hug.bench",
        "version": 1,
        "created_by": "hug bench --verify",
        "hand": "hand.npz",
        "hand_checksum": source_doc.get("hand_checksum"),
        "sim_hand": "sim_hand/hand.json",
        "protocol": source_doc["protocol"],
        "objects": objects,
        "views": [],
    }
    write_json(out / "bench.json", doc)
    return out
