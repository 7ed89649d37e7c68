"""An object's visual appearance, kept with its asset (``meta.json``, key ``appearance``).

``rgb`` is the source mesh's mean vertex, face or texture colour when it has one, else a colour
seeded by the object's name (``source`` says which), so that the same object looks the same in
every renderer; the pattern is dark dots on about 6 mm texels (``sim/dress.py`` draws it).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
from trimesh.visual import ColorVisuals, TextureVisuals

from aria2mesh.errors import InputError


@dataclass(frozen=True)
class Appearance:
    """One object's look: base colour (linear 0-1 RGB) and where it came from."""

    rgb: tuple[float, float, float]
    source: str  # "mesh vertex colours" | "mesh face colours" | "mesh texture" | "seeded"

    def to_json(self) -> dict:
        return {"rgb": [round(float(c), 4) for c in self.rgb], "pattern": "dots", "source": self.source}

    @classmethod
    def from_json(cls, doc: dict) -> Appearance:
        rgb = tuple(float(c) for c in doc["rgb"])
        if len(rgb) != 3:
            raise InputError(f"appearance.rgb: expected 3 numbers, got {doc['rgb']!r}")
        return cls(rgb, doc.get("source", "seeded"))


def name_seed(name: str) -> int:
    return int.from_bytes(name.encode()[:8].ljust(8, b"\0"), "little")


def seeded_appearance(name: str) -> Appearance:
    """A saturated colour from the name: the same object looks the same in every renderer."""
    rng = np.random.default_rng(name_seed(name))
    hue = rng.uniform(0, 1)
    base = np.array([0.5 + 0.4 * np.cos(2 * np.pi * (hue + k / 3)) for k in range(3)])
    return Appearance(tuple(np.clip(base, 0.1, 0.95).tolist()), "seeded")


def mesh_appearance(mesh: trimesh.Trimesh, name: str) -> Appearance:
    """The source mesh's own mean colour when it carries one, else :func:`seeded_appearance`."""
    visual = mesh.visual
    if isinstance(visual, TextureVisuals):  # kind "texture"
        image = getattr(visual.material, "image", None) or getattr(visual.material, "baseColorTexture", None)
        if image is not None:
            rgb = np.asarray(image.convert("RGB"), float).reshape(-1, 3).mean(0) / 255.0
            return Appearance(tuple(rgb.tolist()), "mesh texture")
    if isinstance(visual, ColorVisuals) and visual.kind in ("vertex", "face"):
        colours = visual.vertex_colors if visual.kind == "vertex" else visual.face_colors
        rgb = np.asarray(colours, float)[:, :3].mean(0) / 255.0
        return Appearance(tuple(rgb.tolist()), f"mesh {visual.kind} colours")
    return seeded_appearance(name)


def read_appearance(asset_dir: Path) -> Appearance:
    """The appearance in an asset's meta.json; assets built before it was recorded get the seeded one."""
    meta = json.loads((asset_dir / "meta.json").read_text())
    doc = meta.get("appearance")
    return Appearance.from_json(doc) if doc else seeded_appearance(meta["name"])
