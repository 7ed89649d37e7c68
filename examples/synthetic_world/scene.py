"""The MuJoCo model a synthetic recording is rendered from: one bench scene, textured, plus the
skin-coloured canonical hand as a deformable mesh.

Everything is static (rendering only, no physics): the objects sit at their bench poses
``T_world_object`` on a 1.2 x 0.8 m table whose top is z = 0, above a floor. Surfaces get
random-dot textures, so that stereo matching has something to lock on to, as on real objects;
meshes get cylindrical texture coordinates in units of 4 cm for that. Stereo runs on the SLAM
cameras, whose pixel is about 3.5 mm at 0.5 m (the RGB camera's about 2.5 mm): object texels are
``4 cm / OBJECT_TEXELS`` (about 6 mm), coarse enough for them to resolve. (Finer dots, 2.5 mm,
averaged away in the SLAM images: a small dark object read as one flat patch, and stereo on it
gave the table's disparity to half of it, depending on chance.) The table's and floor's 3 mm
random dots read as a fine speckle, which matches well.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

HAND_GROUP = 1  # geom group of the hand (drawn by default), hidden while the hand is away
HAND_GEOM = "hand_skin"
SKIN_RGBA = (0.86, 0.66, 0.55, 1.0)
OBJECT_TEXELS = 7  # random-dot texels per 4 cm of an object's surface


def _fmt(values) -> str:
    return " ".join(f"{v:.9g}" for v in np.asarray(values, float).ravel())


def _uv_mesh(src: Path, dst: Path) -> None:
    """Copy a mesh with cylindrical texture coordinates (about the object's z axis): u from the
    azimuth, v from the height, both in units of about 4 cm so the texture density is metric."""
    mesh = trimesh.load(src, force="mesh", process=False)
    v = mesh.vertices - mesh.vertices.mean(0)
    radius = max(float(np.linalg.norm(v[:, :2], axis=1).max()), 0.01)
    u = (np.arctan2(v[:, 1], v[:, 0]) / (2 * np.pi) + 0.5) * (2 * np.pi * radius / 0.04)
    w = (mesh.vertices[:, 2] - mesh.vertices[:, 2].min()) / 0.04
    lines = [f"v {a:.7f} {b:.7f} {c:.7f}" for a, b, c in mesh.vertices]
    lines += [f"vt {a:.5f} {b:.5f}" for a, b in zip(u, w, strict=True)]
    lines += [f"f {a + 1}/{a + 1} {b + 1}/{b + 1} {c + 1}/{c + 1}" for a, b, c in mesh.faces]
    dst.parent.mkdir(parents=True, exist_ok=True)
    dst.write_text("\n".join(lines) + "\n")


def _colour(name: str) -> np.ndarray:
    rng = np.random.default_rng(int.from_bytes(name.encode()[:8].ljust(8, b"\0"), "little"))
    hue = rng.uniform(0, 1)
    base = np.array([0.5 + 0.4 * np.cos(2 * np.pi * (hue + k / 3)) for k in range(3)])
    return np.clip(base, 0.1, 0.95)


def _dot_texture(asset: ET.Element, name: str, rgb1, rgb2, mark, density: float, size: int) -> None:
    """A ``size``-texel square of ``rgb1`` with random dots of ``mark`` (``density`` of the texels)."""
    attrs = {"name": f"{name}_tex", "type": "2d", "builtin": "flat", "mark": "random", "random": str(density)}
    colours = {"rgb1": _fmt(rgb1), "rgb2": _fmt(rgb2), "markrgb": _fmt(mark)}
    ET.SubElement(asset, "texture", {**attrs, **colours, "width": str(size), "height": str(size)})


def write_scene(
    scene_json: Path, hand_vertices: np.ndarray, hand_faces: np.ndarray, work: Path
) -> tuple[Path, list[str]]:
    """``work/scene.xml`` for the bench scene described by ``scene_json``; returns the path and
    the object body names in scene order."""
    scene = json.loads(scene_json.read_text())
    root = ET.Element("mujoco", {"model": f"recording_{scene['name']}"})
    ET.SubElement(root, "compiler", {"meshdir": "meshes", "texturedir": "."})
    visual = ET.SubElement(root, "visual")
    ET.SubElement(visual, "headlight", {"ambient": "0.35 0.35 0.35", "diffuse": "0.45 0.45 0.45"})
    ET.SubElement(visual, "map", {"znear": "0.005", "zfar": "20"})
    asset = ET.SubElement(root, "asset")
    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", {"pos": "0.3 -0.4 2.0", "dir": "-0.1 0.2 -1", "diffuse": "0.6 0.6 0.6"})
    for name, rgb1, rgb2, repeat in (
        ("table", (0.62, 0.45, 0.30), (0.45, 0.31, 0.20), (3.2, 2.1)),
        ("floor", (0.55, 0.55, 0.58), (0.35, 0.35, 0.38), (20, 20)),
    ):
        _dot_texture(asset, name, rgb1, rgb2, rgb2, 0.5, 128)
        ET.SubElement(
            asset, "material", {"name": f"{name}_mat", "texture": f"{name}_tex", "texrepeat": _fmt(repeat)}
        )
    sx, sy, sz = scene["table"]["size_m"]
    table = ET.SubElement(world, "body", {"name": "table", "pos": f"0 0 {-sz / 2}"})
    ET.SubElement(
        table, "geom", {"type": "box", "size": _fmt([sx / 2, sy / 2, sz / 2]), "material": "table_mat"}
    )
    ET.SubElement(
        world,
        "geom",
        {"name": "floor", "type": "plane", "size": "4 4 0.1", "pos": "0 0 -0.75", "material": "floor_mat"},
    )
    names = []
    for obj in scene["objects"]:
        name = obj["name"]
        src = scene_json.parent / obj["asset"] / "visual.obj"
        _uv_mesh(src, work / "meshes" / f"{name}.obj")
        c = _colour(name)
        _dot_texture(asset, name, c, c * 0.55, c * 0.5, 0.45, OBJECT_TEXELS)  # dark dots, as on the table
        ET.SubElement(asset, "material", {"name": f"{name}_mat", "texture": f"{name}_tex", "specular": "0.2"})
        ET.SubElement(asset, "mesh", {"name": f"{name}_mesh", "file": f"{name}.obj"})
        T = np.array(obj["T_world_object"])
        quat = Rotation.from_matrix(T[:3, :3]).as_quat(scalar_first=True)
        body = ET.SubElement(world, "body", {"name": name, "pos": _fmt(T[:3, 3]), "quat": _fmt(quat)})
        ET.SubElement(body, "geom", {"type": "mesh", "mesh": f"{name}_mesh", "material": f"{name}_mat"})
        names.append(name)
    ET.SubElement(
        asset, "material", {"name": "skin", "rgba": _fmt(SKIN_RGBA), "specular": "0.15", "shininess": "0.3"}
    )
    ET.SubElement(
        asset, "mesh", {"name": "hand_mesh", "vertex": _fmt(hand_vertices), "face": _fmt(hand_faces)}
    )
    hand = ET.SubElement(world, "body", {"name": "hand"})
    ET.SubElement(
        hand,
        "geom",
        {
            "name": HAND_GEOM,
            "type": "mesh",
            "mesh": "hand_mesh",
            "material": "skin",
            "group": str(HAND_GROUP),
            "contype": "0",
            "conaffinity": "0",
        },
    )
    path = work / "scene.xml"
    ET.indent(root)
    path.write_text(ET.tostring(root, encoding="unicode"))
    return path, names
