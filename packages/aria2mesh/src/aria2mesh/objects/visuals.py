"""The visual meshes of one object description, placed as its own parser places them.

- **MJCF** is compiled by MuJoCo (so ``meshdir``, ``assetdir``, ``scale``, ``.msh``, defaults
  and poses mean what they mean to MuJoCo): the mesh geoms that collide with nothing, else
  those whose names do not look like collision pieces (``COLLISION_NAME``), in the world frame
  at ``qpos0``.
- **URDF** is read with ElementTree: every link's ``<visual>`` (mesh with ``scale``, box,
  cylinder, sphere) placed by its ``origin`` and the joints' origins at zero.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

from aria2mesh.errors import InputError, one_line
from aria2mesh.mesh.load import load_mesh

COLLISION_NAME = re.compile(r"(contact|collision|_col\b|^col_|hull)", re.IGNORECASE)


def mjcf_visual_parts(path: Path) -> list[trimesh.Trimesh]:
    """The visual meshes of an MJCF model as MuJoCo compiles it, in its world frame at qpos0."""
    import mujoco

    try:
        model = mujoco.MjModel.from_xml_path(str(path))
    except ValueError as exc:
        raise InputError(f"{path}: MuJoCo cannot load it ({one_line(exc)})") from None
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    meshes = [g for g in range(model.ngeom) if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH]
    if not meshes:
        raise InputError(f"{path}: no mesh geom (not an object model)")
    visual = [g for g in meshes if model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0]
    if not visual:
        names = {g: mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or "" for g in meshes}
        visual = [g for g in meshes if not COLLISION_NAME.search(names[g])] or meshes
    parts = []
    for g in visual:
        m = model.geom_dataid[g]
        v0, nv = model.mesh_vertadr[m], model.mesh_vertnum[m]
        f0, nf = model.mesh_faceadr[m], model.mesh_facenum[m]
        R = data.geom_xmat[g].reshape(3, 3)
        vertices = model.mesh_vert[v0 : v0 + nv].astype(np.float64) @ R.T + data.geom_xpos[g]
        parts.append(trimesh.Trimesh(vertices, model.mesh_face[f0 : f0 + nf].copy(), process=False))
    return parts


def _origin(element: ET.Element | None) -> np.ndarray:
    """The 4 x 4 transform of a URDF ``<origin xyz rpy>`` (fixed-axis roll, pitch, yaw)."""
    T = np.eye(4)
    if element is not None:
        T[:3, 3] = [float(v) for v in element.get("xyz", "0 0 0").split()]
        T[:3, :3] = Rotation.from_euler(
            "xyz", [float(v) for v in element.get("rpy", "0 0 0").split()]
        ).as_matrix()
    return T


def _urdf_mesh_path(urdf: Path, filename: str) -> Path:
    """A URDF mesh reference as a file: relative to the URDF, ``file://``, or ``package://PKG/REL``
    looked up as PKG/REL or REL next to the URDF and in every folder above it."""
    if filename.startswith("file://"):
        return Path(filename[len("file://") :])
    if not filename.startswith("package://"):
        return urdf.parent / filename
    package, _, rel = filename[len("package://") :].partition("/")
    for folder in [urdf.parent, *urdf.parent.parents]:
        for candidate in (folder / package / rel, folder / rel):
            if candidate.is_file():
                return candidate
    return urdf.parent / rel  # missing: reported by the loader with this path


def urdf_visual_parts(path: Path) -> list[trimesh.Trimesh]:
    """The visual geometry of every link of a URDF, placed with the joints at zero."""
    try:
        robot = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise InputError(f"{path}: not readable XML ({exc})") from None
    parent_of = {}
    for joint in robot.iter("joint"):
        parent, child = joint.find("parent"), joint.find("child")
        if parent is not None and child is not None:
            parent_of[child.get("link")] = (parent.get("link"), _origin(joint.find("origin")))

    def pose(link: str | None, depth: int = 0) -> np.ndarray:
        if link not in parent_of or depth > 64:
            return np.eye(4)
        parent, T = parent_of[link]
        return pose(parent, depth + 1) @ T

    parts = []
    for link in robot.iter("link"):
        for visual in link.findall("visual"):
            geometry = visual.find("geometry")
            shape = None if geometry is None else next(iter(geometry), None)
            if shape is None:
                continue
            if shape.tag == "mesh":
                mesh = load_mesh(_urdf_mesh_path(path, shape.get("filename", "")))
                mesh.apply_scale([float(v) for v in shape.get("scale", "1 1 1").split()])
            elif shape.tag == "box":
                mesh = trimesh.creation.box([float(v) for v in shape.get("size", "0 0 0").split()])
            elif shape.tag == "cylinder":
                mesh = trimesh.creation.cylinder(float(shape.get("radius", 0)), float(shape.get("length", 0)))
            elif shape.tag == "sphere":
                mesh = trimesh.creation.icosphere(3, float(shape.get("radius", 0)))
            else:
                raise InputError(
                    f"{path}: link {link.get('name')!r}: geometry <{shape.tag}> is not supported"
                )
            mesh.apply_transform(pose(link.get("name")) @ _origin(visual.find("origin")))
            parts.append(mesh)
    if not parts:
        raise InputError(f"{path}: no <visual> geometry (not an object description)")
    return parts
