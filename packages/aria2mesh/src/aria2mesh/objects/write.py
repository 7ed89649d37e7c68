"""Writing generated or imported objects as scene directories for ``aria2mesh build``."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import trimesh

from aria2mesh.io.atomic import atomic_path
from aria2mesh.io.scene_source import write_scene_source


def write_scenes(
    objects: Sequence[tuple[str, str, str, float, trimesh.Trimesh | Path]],
    out: Path,
    per_scene: int,
    prefix: str = "scene",
) -> list[Path]:
    """Group (name, category, size, mass_g, mesh or mesh file) into scenes of ``per_scene``.

    Meshes given as Trimesh are written as OBJ inside the scene; files are referenced by path.
    """
    dirs = []
    for start in range(0, len(objects), per_scene):
        scene_dir = out / f"{prefix}_{start // per_scene:03d}"
        (scene_dir / "meshes").mkdir(parents=True, exist_ok=True)
        entries = []
        for name, category, size, mass_g, mesh in objects[start : start + per_scene]:
            if isinstance(mesh, trimesh.Trimesh):
                rel = f"meshes/{name}.obj"
                with atomic_path(scene_dir / rel) as tmp:
                    mesh.export(tmp, file_type="obj")
            else:
                rel = str(Path(mesh).resolve())
            entries.append({"name": name, "category": category, "size": size, "mass_g": mass_g, "mesh": rel})
        write_scene_source(scene_dir, scene_dir.name, entries)
        dirs.append(scene_dir)
    return dirs
