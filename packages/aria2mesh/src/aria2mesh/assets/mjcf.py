"""Writers of MJCF and URDF for one rigid object, and of a tabletop scene of several objects."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aria2mesh.assets import contact


@dataclass(frozen=True)
class RigidObject:
    """What the writers need: files relative to the object folder, mass properties in the
    object frame (origin under the centre of mass on the table plane, z up)."""

    name: str
    visual_file: str
    part_files: list[str]
    mass: float
    com: np.ndarray
    inertia: np.ndarray  # 3x3 about the centre of mass, kg m^2


def numbers(values: np.ndarray | list[float]) -> str:
    """Space-separated, 9 significant digits: numbers as MJCF attribute text."""
    return " ".join(f"{v:.9g}" for v in np.asarray(values, float).ravel())


def _full_inertia(i: np.ndarray) -> str:
    return numbers([i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]])


def _defaults(root: ET.Element) -> None:
    default = ET.SubElement(root, "default")
    vis = ET.SubElement(default, "default", {"class": "visual"})
    ET.SubElement(vis, "geom", {"contype": "0", "conaffinity": "0", "group": "2", "rgba": "0.8 0.8 0.8 1"})
    col = ET.SubElement(default, "default", {"class": "collision"})
    ET.SubElement(col, "geom", {"group": "3", "rgba": "0.2 0.6 0.9 0.5", **contact.OBJECT_COLLISION})


def _add_object(
    asset: ET.Element,
    parent: ET.Element,
    obj: RigidObject,
    prefix: str,
    pos: np.ndarray,
    quat: np.ndarray | None = None,
) -> None:
    """Mesh assets (paths relative to the model's meshdir) and a free body."""
    ET.SubElement(asset, "mesh", {"name": f"{obj.name}_visual", "file": f"{prefix}{obj.visual_file}"})
    for i, part in enumerate(obj.part_files):
        ET.SubElement(asset, "mesh", {"name": f"{obj.name}_part{i:02d}", "file": f"{prefix}{part}"})
    attrs = {"name": obj.name, "pos": numbers(pos)}
    if quat is not None:
        attrs["quat"] = numbers(quat)
    body = ET.SubElement(parent, "body", attrs)
    ET.SubElement(body, "freejoint", {"name": f"{obj.name}_free"})
    ET.SubElement(
        body,
        "inertial",
        {"pos": numbers(obj.com), "mass": f"{obj.mass:.9g}", "fullinertia": _full_inertia(obj.inertia)},
    )
    ET.SubElement(body, "geom", {"class": "visual", "type": "mesh", "mesh": f"{obj.name}_visual"})
    for i in range(len(obj.part_files)):
        ET.SubElement(
            body,
            "geom",
            {
                "name": f"{obj.name}_col{i:02d}",
                "class": "collision",
                "type": "mesh",
                "mesh": f"{obj.name}_part{i:02d}",
            },
        )


def _model(name: str) -> tuple[ET.Element, ET.Element, ET.Element]:
    root = ET.Element("mujoco", {"model": name})
    ET.SubElement(root, "compiler", {"angle": "radian", "meshdir": ".", "autolimits": "true"})
    ET.SubElement(root, "option", contact.OPTION)
    _defaults(root)
    return root, ET.SubElement(root, "asset"), ET.SubElement(root, "worldbody")


def _text(root: ET.Element) -> str:
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


def object_mjcf(obj: RigidObject) -> str:
    """A standalone model with the object as a free body at the origin."""
    root, asset, world = _model(obj.name)
    _add_object(asset, world, obj, "", np.zeros(3))
    return _text(root)


def object_urdf(obj: RigidObject) -> str:
    robot = ET.Element("robot", {"name": obj.name})
    link = ET.SubElement(robot, "link", {"name": obj.name})
    inertial = ET.SubElement(link, "inertial")
    ET.SubElement(inertial, "origin", {"xyz": numbers(obj.com), "rpy": "0 0 0"})
    ET.SubElement(inertial, "mass", {"value": f"{obj.mass:.9g}"})
    i = obj.inertia
    ET.SubElement(
        inertial,
        "inertia",
        {
            k: f"{v:.9g}"
            for k, v in zip(
                ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"),
                (i[0, 0], i[0, 1], i[0, 2], i[1, 1], i[1, 2], i[2, 2]),
                strict=True,
            )
        },
    )
    visual = ET.SubElement(link, "visual")
    ET.SubElement(ET.SubElement(visual, "geometry"), "mesh", {"filename": obj.visual_file})
    for part in obj.part_files:
        col = ET.SubElement(link, "collision")
        ET.SubElement(ET.SubElement(col, "geometry"), "mesh", {"filename": part})
    ET.indent(robot)
    return '<?xml version="1.0"?>\n' + ET.tostring(robot, encoding="unicode") + "\n"


def scene_mjcf(name: str, placed: list[tuple[RigidObject, str, np.ndarray]]) -> str:
    """A table (top at z = 0) with objects; ``placed`` = (object, folder prefix, position)."""
    root, asset, world = _model(name)
    ET.SubElement(root, "visual").append(
        ET.Element("headlight", {"diffuse": "0.6 0.6 0.6", "ambient": "0.3 0.3 0.3"})
    )
    hx, hy, hz = contact.TABLE_SIZE
    ET.SubElement(world, "light", {"pos": "0 0 1.5", "dir": "0 0 -1", "directional": "true"})
    ET.SubElement(
        world,
        "geom",
        {
            "name": "table",
            "type": "box",
            "size": numbers([hx, hy, hz]),
            "pos": numbers([0, 0, -hz]),
            **contact.TABLE,
        },
    )
    for obj, prefix, pos in placed:
        _add_object(asset, world, obj, prefix, pos)
    return _text(root)


def write_text(path: Path, text: str) -> None:
    path.write_text(text)
