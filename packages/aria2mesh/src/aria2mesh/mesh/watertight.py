"""Watertight meshes: keep a clean closed input, otherwise alpha-wrap it with PyMeshLab."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pymeshlab
import trimesh

from aria2mesh.errors import InputError


@dataclass(frozen=True)
class WrapParams:
    """Alpha-wrap parameters as fractions of the bounding-box diagonal.

    alpha is the size of the ball that cannot pass through the wrap (smaller keeps more detail,
    costs more time); offset is how far outside the input the wrap sits.
    """

    alpha: float = 0.01
    offset: float = 0.0005


def is_closed_manifold(mesh: trimesh.Trimesh) -> bool:
    return bool(mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0)


def alpha_wrap(mesh: trimesh.Trimesh, params: WrapParams) -> trimesh.Trimesh:
    diag = float(np.linalg.norm(mesh.extents))
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(mesh.vertices, mesh.faces))
    ms.generate_alpha_wrap(
        alpha=pymeshlab.PureValue(params.alpha * diag), offset=pymeshlab.PureValue(params.offset * diag)
    )
    m = ms.current_mesh()
    return trimesh.Trimesh(m.vertex_matrix(), m.face_matrix(), process=True)


def check_not_flat(mesh: trimesh.Trimesh, name: str, min_thickness_m: float = 2e-4) -> None:
    """A mesh thinner than ``min_thickness_m`` in some direction encloses no volume."""
    thickness = float(mesh.extents.min()) if len(mesh.vertices) else 0.0
    if thickness < min_thickness_m:
        raise InputError(f"{name}: zero volume (the mesh is flat: {thickness * 1e3:.3f} mm thick)")


def make_watertight(
    mesh: trimesh.Trimesh, name: str, params: WrapParams, force_wrap: bool = False
) -> tuple[trimesh.Trimesh, str]:
    """A closed, outward-oriented mesh and how it was obtained ("input" or "alpha_wrap")."""
    check_not_flat(mesh, name)
    if not force_wrap:
        candidate = mesh.copy()
        candidate.fix_normals()
        if is_closed_manifold(candidate):
            return candidate, "input"
    wrapped = alpha_wrap(mesh, params)
    wrapped.fix_normals()
    if not is_closed_manifold(wrapped):
        raise InputError(f"{name}: alpha wrap did not produce a closed mesh (is the input degenerate?)")
    return wrapped, "alpha_wrap"


def check_volume(mesh: trimesh.Trimesh, name: str, min_volume_m3: float = 1e-8) -> float:
    volume = float(mesh.volume)
    if not np.isfinite(volume) or volume < min_volume_m3:
        raise InputError(f"{name}: zero volume ({volume:.3g} m^3); expected a solid object")
    return volume
