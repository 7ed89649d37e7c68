"""Binary glTF 2.0 (``.glb``) scenes: hand meshes and coloured points that any 3-D viewer opens.

A scene is a list of items under one root node whose ``matrix`` takes the items' frame to
glTF's (metres, +y up): meshes are triangle lists with one colour each, point clouds are
``POINTS`` primitives with a colour per point. Positions are float32, triangle indices uint32.
The layout is the glTF 2.0 specification's: a 12-byte header, a JSON chunk padded with spaces
and a binary chunk padded with zeros, each to 4 bytes.
"""

from __future__ import annotations

import json
import os
import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hug_grasp import __version__
from hug_grasp.errors import InputError
from hug_grasp.io.atomic import atomic_path

MAGIC, JSON_CHUNK, BIN_CHUNK = 0x46546C67, 0x4E4F534A, 0x004E4942
FLOAT, UINT32 = 5126, 5125
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963
# The frames a scene's items are given in, to glTF's y-up: OpenCV camera (x right, y down,
# z forward) and a z-up world.
CAMERA_TO_GLTF = np.diag([1.0, -1.0, -1.0, 1.0])
Z_UP_TO_GLTF = np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0], [0, -1.0, 0, 0], [0, 0, 0, 1.0]])


@dataclass(frozen=True)
class GlbMesh:
    name: str
    vertices: np.ndarray  # (V, 3) metres
    faces: np.ndarray  # (F, 3) vertex indices, counter-clockwise seen from outside
    rgba: tuple[float, float, float, float]  # 0..1


@dataclass(frozen=True)
class GlbPoints:
    name: str
    points: np.ndarray  # (P, 3) metres
    colours: np.ndarray  # (P, 3) RGB, 0..1


def write_glb(
    path: str | os.PathLike[str], items: list[GlbMesh | GlbPoints], *, matrix: np.ndarray | None = None
) -> Path:
    """Write ``items`` as one glTF 2.0 binary scene (atomically); ``matrix`` (4, 4) takes their
    frame to glTF's (e.g. ``CAMERA_TO_GLTF``; default the identity). Raises ``InputError`` for
    an item whose arrays have the wrong shape, are not finite or index past their vertices."""
    blob = bytearray()
    views: list[dict] = []
    accessors: list[dict] = []

    def add(array: np.ndarray, kind: str, component: int, target: int, bounds: bool = False) -> int:
        while len(blob) % 4:
            blob.append(0)
        data = np.ascontiguousarray(array).tobytes()
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data), "target": target})
        blob.extend(data)
        accessor = {
            "bufferView": len(views) - 1,
            "componentType": component,
            "count": len(array),
            "type": kind,
        }
        if bounds:
            accessor |= {"min": array.min(0).tolist(), "max": array.max(0).tolist()}
        accessors.append(accessor)
        return len(accessors) - 1

    meshes, materials, nodes = [], [], []
    for item in items:
        if isinstance(item, GlbMesh):
            v, f = _checked(item.name, item.vertices, 3), np.asarray(item.faces)
            if f.ndim != 2 or f.shape[1] != 3 or len(f) == 0 or f.min() < 0 or f.max() >= len(v):
                raise InputError(f"{item.name}: faces: expected (F, 3) indices below {len(v)}")
            position = add(v.astype(np.float32), "VEC3", FLOAT, ARRAY_BUFFER, bounds=True)
            indices = add(f.astype(np.uint32).reshape(-1), "SCALAR", UINT32, ELEMENT_ARRAY_BUFFER)
            materials.append(
                {
                    "name": item.name,
                    "pbrMetallicRoughness": {
                        "baseColorFactor": [float(c) for c in item.rgba],
                        "metallicFactor": 0.0,
                        "roughnessFactor": 0.7,
                    },
                    "doubleSided": True,
                    **({"alphaMode": "BLEND"} if item.rgba[3] < 1 else {}),
                }
            )
            primitive = {
                "attributes": {"POSITION": position},
                "indices": indices,
                "material": len(materials) - 1,
                "mode": 4,
            }
        else:
            p = _checked(item.name, item.points, 3)
            c = _checked(item.name, item.colours, 3)
            if len(c) != len(p):
                raise InputError(f"{item.name}: colours: expected {len(p)} rows, got {len(c)}")
            position = add(p.astype(np.float32), "VEC3", FLOAT, ARRAY_BUFFER, bounds=True)
            colour = add(np.clip(c, 0, 1).astype(np.float32), "VEC3", FLOAT, ARRAY_BUFFER)
            primitive = {"attributes": {"POSITION": position, "COLOR_0": colour}, "mode": 0}
        meshes.append({"name": item.name, "primitives": [primitive]})
        nodes.append({"name": item.name, "mesh": len(meshes) - 1})
    root = np.eye(4) if matrix is None else np.asarray(matrix, np.float64)
    nodes.append(
        {
            "name": "root",
            "children": list(range(len(items))),
            "matrix": root.T.reshape(-1).tolist(),  # glTF matrices are column-major
        }
    )
    doc = {
        "asset": {"version": "2.0", "generator": f"hug {__version__}"},
        "scene": 0,
        "scenes": [{"nodes": [len(nodes) - 1]}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(blob)}],
    }
    if not materials:
        del doc["materials"]
    text = json.dumps(doc, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    blob.extend(b"\0" * (-len(blob) % 4))
    total = 12 + 8 + len(text) + 8 + len(blob)
    out = struct.pack("<III", MAGIC, 2, total) + struct.pack("<II", len(text), JSON_CHUNK) + text
    out += struct.pack("<II", len(blob), BIN_CHUNK) + bytes(blob)
    path = Path(path)
    with atomic_path(path) as tmp:
        tmp.write_bytes(out)
    return path


def _checked(name: str, array: np.ndarray, width: int) -> np.ndarray:
    a = np.asarray(array, np.float64)
    if a.ndim != 2 or a.shape[1] != width or len(a) == 0 or not np.isfinite(a).all():
        raise InputError(f"{name}: expected a finite (N, {width}) array with N > 0, got shape {a.shape}")
    return a
