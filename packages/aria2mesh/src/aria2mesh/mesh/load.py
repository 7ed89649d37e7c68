"""Loading and cleaning meshes, with one-line errors that name the file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

from aria2mesh.errors import InputError


def load_mesh(path: Path) -> trimesh.Trimesh:
    """Any format trimesh reads, scenes flattened into one mesh (metres as stored)."""
    if not path.is_file():
        raise InputError(f"{path}: mesh file not found")
    try:
        loaded = trimesh.load(path, force="mesh", process=False)
    except Exception as exc:  # trimesh raises many types for unreadable files
        raise InputError(f"{path}: unreadable mesh ({type(exc).__name__}: {exc})") from None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise InputError(f"{path}: empty mesh (no triangles)")
    return loaded


class NonManifoldMesh(InputError):
    """A mesh with edges shared by more than two faces: alpha wrapping (``repair``) rebuilds it."""


def clean_mesh(mesh: trimesh.Trimesh, name: str) -> trimesh.Trimesh:
    """Merge duplicate vertices, drop degenerate and repeated faces and unused vertices.

    Raises ``NonManifoldMesh`` (an InputError) for meshes with edges shared by more than two
    faces, which no downstream step can interpret reliably.
    """
    mesh = trimesh.Trimesh(np.asarray(mesh.vertices, float), np.asarray(mesh.faces), process=False)
    finite = np.isfinite(mesh.vertices).all(1)
    if not finite.all():
        raise InputError(f"{name}: {int((~finite).sum())} vertices are NaN or infinite")
    mesh.merge_vertices()
    mesh.update_faces(mesh.nondegenerate_faces())
    mesh.update_faces(mesh.unique_faces())
    mesh.remove_unreferenced_vertices()
    if len(mesh.faces) == 0:
        raise InputError(f"{name}: empty mesh after removing degenerate faces")
    _, counts = np.unique(mesh.edges_sorted, axis=0, return_counts=True)
    if (counts > 2).any():
        raise NonManifoldMesh(
            f"{name}: non-manifold mesh ({int((counts > 2).sum())} edges shared by more than two faces); "
            'set "repair": true for this object, or build with repair auto, to rebuild it by alpha wrapping'
        )
    return mesh
