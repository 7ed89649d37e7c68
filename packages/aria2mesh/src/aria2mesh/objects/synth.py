"""A procedural library of everyday-like objects in 5 categories x 3 size bins.

Every shape is built with manifold3d (exact CSG, always watertight) in a z-up frame with its
base on z = 0, in metres. Sizes follow the bins used everywhere in the project (max extent:
small <= 10 cm < medium <= 16 cm < large, up to about 30 cm); masses come from an effective
density per kind of object (a filled can, a hollow ball, a ceramic mug ...), clamped to a
graspable 20 g - 1.5 kg.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import manifold3d as m3d
import numpy as np
import trimesh

from aria2mesh.errors import InputError
from aria2mesh.mesh.plausibility import SIZE_BINS_M

if TYPE_CHECKING:
    from aria2mesh.mesh.compare import Surface

CATEGORIES = ("cylindrical", "spheroidal", "prismatic", "appendaged", "amorphous")
SIZES = ("small", "medium", "large")
SIZE_LIMITS_M = SIZE_BINS_M  # largest extent per size bin, metres (one definition: mesh.plausibility)
SEGMENTS = 48


@dataclass(frozen=True)
class SynthObject:
    """One generated object: a watertight mesh (metres, base on z = 0) and its labels."""

    name: str
    kind: str
    category: str
    size: str
    mass_g: float
    mesh: trimesh.Trimesh
    nearest_avoided_m: float | None = None  # Chamfer distance to the closest avoided object


def size_bin(extent_m: float) -> str:
    """The size bin of an object from its largest extent in metres."""
    if extent_m <= 0.10:
        return "small"
    return "medium" if extent_m <= 0.16 else "large"


def _mesh(shape: m3d.Manifold) -> trimesh.Trimesh:
    m = shape.to_mesh()
    mesh = trimesh.Trimesh(np.asarray(m.vert_properties)[:, :3], np.asarray(m.tri_verts), process=True)
    lo = mesh.bounds[0]
    mesh.apply_translation([-mesh.centroid[0], -mesh.centroid[1], -lo[2]])
    return mesh


def _cyl(h: float, r: float, r_top: float | None = None) -> m3d.Manifold:
    return m3d.Manifold.cylinder(h, r, r if r_top is None else r_top, SEGMENTS)


def _lathe(profile: list[tuple[float, float]]) -> m3d.Manifold:
    """Revolve a (radius, height) profile, closed along the axis, about z."""
    pts = [(0.0, profile[0][1]), *profile, (0.0, profile[-1][1])]
    return m3d.CrossSection([pts]).revolve(SEGMENTS)


def _torus_handle(r_ring: float, r_tube: float) -> m3d.Manifold:
    """A half torus in the xz plane, opening toward -x (a mug handle)."""
    ring = m3d.CrossSection.circle(r_tube, 24).translate([r_ring, 0]).revolve(SEGMENTS, 180)
    return ring.rotate([90, 0, 0]).rotate([0, 0, -90])


# --- kinds -----------------------------------------------------------------------------------
# Each takes (rng, size) and returns (shape, kind, effective density in kg/m^3).


def can(rng: np.random.Generator, size: str) -> tuple[m3d.Manifold, str, float]:
    h = {"small": 0.075, "medium": 0.122, "large": 0.20}[size] * rng.uniform(0.9, 1.05)
    r = {"small": 0.027, "medium": 0.033, "large": 0.038}[size] * rng.uniform(0.9, 1.1)
    body = _cyl(h - 0.004, r).translate([0, 0, 0.002]) + _cyl(0.002, r * 0.92).translate([0, 0, h - 0.002])
    return body + _cyl(0.002, r * 0.92), "can", rng.uniform(350, 650)


def bottle(rng: np.random.Generator, size: str) -> tuple[m3d.Manifold, str, float]:
    h = {"small": 0.095, "medium": 0.155, "large": 0.27}[size] * rng.uniform(0.92, 1.0)
    r = {"small": 0.020, "medium": 0.030, "large": 0.038}[size] * rng.uniform(0.9, 1.1)
    neck = r * 0.4
    profile = [
        (r * 0.9, 0.0),
        (r, 0.01),
        (r, 0.6 * h),
        (neck, 0.82 * h),
        (neck, 0.97 * h),
        (neck * 1.1, 0.97 * h),
        (neck * 1.1, h),
    ]
    return _lathe(profile), "bottle", rng.uniform(300, 600)


def cup(rng: np.random.Generator, size: str) -> tuple[m3d.Manifold, str, float]:
    h = {"small": 0.08, "medium": 0.12, "large": 0.17}[size] * rng.uniform(0.9, 1.0)
    r0, r1 = 0.028 * h / 0.09, 0.038 * h / 0.09
    wall = 0.003
    outer = _cyl(h, r0, r1)
    inner = _cyl(h, r0 - wall, r1 - wall).translate([0, 0, wall])
    return outer - inner, "cup", rng.uniform(900, 1200)


def _minor(d: float, size: str, rng: np.random.Generator) -> float:
    """Cross-section diameter of a spheroid: round when small, prolate (one-hand graspable across)
    when medium or large, like a melon, a rugby ball or a papaya."""
    return d if size == "small" else min(d * rng.uniform(0.5, 0.65), 0.085)


def ball(rng: np.random.Generator, size: str) -> tuple[m3d.Manifold, str, float]:
    d = {"small": 0.065, "medium": 0.13, "large": 0.21}[size] * rng.uniform(0.92, 1.05)
    w = _minor(d, size, rng)
    density = {"small": 400.0, "medium": 250.0, "large": 120.0}[size]
    return m3d.Manifold.sphere(0.5, SEGMENTS).scale([d, w, w]).translate([0, 0, w / 2]), "ball", density


def fruit(rng: np.random.Generator, size: str) -> tuple[m3d.Manifold, str, float]:
    d = {"small": 0.075, "medium": 0.13, "large": 0.19}[size] * rng.uniform(0.9, 1.0)
    w = _minor(d, size, rng)
    axes = np.array([d, w * rng.uniform(0.9, 1.0), w * rng.uniform(0.8, 0.95)]) / 2
    lobes = rng.uniform(0.02, 0.06)
    phase = rng.uniform(0, 2 * math.pi)

    def deform(p: np.ndarray) -> np.ndarray:
        theta = np.arctan2(p[:, 1], p[:, 0])
        k = 1.0 + lobes * np.cos(5 * theta + phase) * (
            1 - (p[:, 2] / np.linalg.norm(p, axis=1).clip(1e-9)) ** 2
        )
        q = p * axes * k[:, None]
        q[:, 2] += axes[2]
        return q

    return m3d.Manifold.sphere(1.0, SEGMENTS).warp_batch(deform), "fruit", rng.uniform(800, 950)


def box(rng: np.random.Generator, size: str) -> tuple[m3d.Manifold, str, float]:
    # Large boxes stand on their side like a cereal box, thin enough to grasp across.
    e = {"small": (0.08, 0.05, 0.03), "medium": (0.14, 0.07, 0.05), "large": (0.17, 0.065, 0.24)}[size]
    dims = np.array(e) * rng.uniform(0.85, 1.0, 3)
    return m3d.Manifold.cube(dims.tolist()).translate([0, 0, 0]), "box", rng.uniform(200, 500)


def bar(rng: np.random.Generator, size: str) -> tuple[m3d.Manifold, str, float]:
    e = {"small": (0.09, 0.025, 0.02), "medium": (0.15, 0.035, 0.025), "large": (0.28, 0.04, 0.03)}[size]
    return m3d.Manifold.cube((np.array(e) * rng.uniform(0.85, 1.0, 3)).tolist()), "bar", rng.uniform(500, 900)


def slab(rng: np.random.Generator, size: str) -> tuple[m3d.Manifold, str, float]:
    # Thin, and narrow enough across to pinch from above, like a phone, a remote or a ruler.
    e = {"small": (0.09, 0.05, 0.010), "medium": (0.15, 0.065, 0.012), "large": (0.26, 0.07, 0.02)}[size]
    return m3d.Manifold.cube((np.array(e) * rng.uniform(0.9, 1.0, 3)).tolist()), "slab", rng.uniform(500, 800)


def mug(rng: np.random.Generator, size: str) -> tuple[m3d.Manifold, str, float]:
    h = {"small": 0.06, "medium": 0.095, "large": 0.14}[size] * rng.uniform(0.92, 1.0)
    r = {"small": 0.025, "medium": 0.04, "large": 0.055}[size]
    wall = 0.004
    body = _cyl(h, r) - _cyl(h, r - wall).translate([0, 0, wall])
    ring = 0.3 * h
    handle = _torus_handle(ring, 0.006 if size == "small" else 0.008).translate([r - 0.002, 0, h / 2])
    return body + handle, "mug", rng.uniform(1800, 2200)


def pan(rng: np.random.Generator, size: str) -> tuple[m3d.Manifold, str, float]:
    r = {"small": 0.035, "medium": 0.055, "large": 0.085}[size] * rng.uniform(0.92, 1.0)
    h, wall = 0.3 * r + 0.01, 0.003
    body = _cyl(h, r) - _cyl(h, r - wall).translate([0, 0, wall])
    length = {"small": 0.045, "medium": 0.07, "large": 0.13}[size]
    handle = m3d.Manifold.cube([length, 0.022, 0.012], center=True).translate(
        [r + length / 2 - 0.003, 0, h - 0.008]
    )
    return body + handle, "pan", rng.uniform(2000, 2600)


def hammer(rng: np.random.Generator, size: str) -> tuple[m3d.Manifold, str, float]:
    length = {"small": 0.095, "medium": 0.15, "large": 0.28}[size] * rng.uniform(0.92, 1.0)
    r = {"small": 0.006, "medium": 0.009, "large": 0.014}[size]
    handle = _cyl(length, r).rotate([0, 90, 0]).translate([0, 0, 1.2 * r])
    head_l = {"small": 0.035, "medium": 0.05, "large": 0.10}[size]
    head = m3d.Manifold.cube([2.6 * r, head_l, 2.6 * r]).translate([length - 2.6 * r, -head_l / 2, 0])
    return handle + head, "hammer", rng.uniform(900, 1400)


def brush(rng: np.random.Generator, size: str) -> tuple[m3d.Manifold, str, float]:
    length = {"small": 0.095, "medium": 0.155, "large": 0.24}[size] * rng.uniform(0.92, 1.0)
    w = {"small": 0.012, "medium": 0.016, "large": 0.02}[size]
    handle = m3d.Manifold.cube([0.62 * length, w, 0.6 * w]).translate([0, -w / 2, 0])
    head = m3d.Manifold.cube([0.38 * length, 2.2 * w, 1.6 * w]).translate([0.62 * length, -1.1 * w, 0])
    return handle + head, "brush", rng.uniform(400, 700)


def blob(rng: np.random.Generator, size: str) -> tuple[m3d.Manifold, str, float]:
    d = {"small": 0.07, "medium": 0.12, "large": 0.20}[size] * rng.uniform(0.85, 1.0)
    freq = rng.normal(size=(6, 3)) * 2.0
    amp = rng.uniform(0.05, 0.12, 6) / np.arange(1, 7)
    phase = rng.uniform(0, 2 * math.pi, 6)
    stretch = np.array([1.0, rng.uniform(0.6, 0.9), rng.uniform(0.45, 0.7)])
    if size == "large":  # elongated, one-hand graspable across
        stretch[1:] = np.minimum(stretch[1:], 0.085 / d)

    def deform(p: np.ndarray) -> np.ndarray:
        u = p / np.linalg.norm(p, axis=1, keepdims=True)
        k = 1.0 + (amp * np.sin(u @ freq.T + phase)).sum(1)
        q = p * k[:, None] * stretch * d / 2
        q[:, 2] -= q[:, 2].min()
        return q

    shape = m3d.Manifold.sphere(1.0, SEGMENTS).warp_batch(deform)
    # A flattened underside, as soft or moulded objects have where they rest.
    cut = shape.bounding_box()[2] + 0.15 * (shape.bounding_box()[5] - shape.bounding_box()[2])
    return shape.trim_by_plane([0, 0, 1], cut), "blob", rng.uniform(300, 900)


def toy(rng: np.random.Generator, size: str) -> tuple[m3d.Manifold, str, float]:
    s = {"small": 0.035, "medium": 0.06, "large": 0.10}[size] * rng.uniform(0.9, 1.0)
    w = min(1.0 * s, 0.06)  # narrow enough to grasp across
    base = m3d.Manifold.cube([1.6 * s, w, 0.6 * s]).translate([-0.8 * s, -w / 2, 0])
    head = m3d.Manifold.sphere(min(0.45 * s, 0.035), 32).translate([0.5 * s, 0, 0.95 * s])
    chimney = _cyl(0.7 * s, 0.18 * s).translate([-0.45 * s, 0, 0.55 * s])
    return base + head + chimney, "toy", rng.uniform(200, 600)


KINDS: dict[str, tuple[Callable[[np.random.Generator, str], tuple[m3d.Manifold, str, float]], ...]] = {
    "cylindrical": (can, bottle, cup),
    "spheroidal": (ball, fruit),
    "prismatic": (box, bar, slab),
    "appendaged": (mug, pan, hammer, brush),
    "amorphous": (blob, toy),
}


def make_object(
    category: str,
    size: str,
    index: int,
    seed: int,
    *,
    attempt: int = 0,
    prefix: str = "",
    stretch: float = 0.0,
) -> SynthObject:
    """The ``index``-th object of one category x size cell, deterministic in ``seed``; a later
    ``attempt`` draws other shape parameters for the same kind; ``prefix`` starts its name.

    ``stretch`` > 0 scales the shape by factors drawn in [1 - stretch, 1 + stretch] along x, y
    and z (before the size bin is enforced): the same kinds in proportions the default
    library never has, for a training library that must differ from a benchmark's."""
    stream = [seed, CATEGORIES.index(category), SIZES.index(size), index] + ([attempt] if attempt else [])
    rng = np.random.default_rng(stream)
    kinds = KINDS[category]
    # Rotate through the kinds so that even one or two objects per cell vary across sizes.
    shape, kind, density = kinds[(index + SIZES.index(size)) % len(kinds)](rng, size)
    mesh = _mesh(shape)
    if stretch > 0:
        mesh.apply_scale(rng.uniform(1 - stretch, 1 + stretch, 3))
    if size_bin(float(mesh.extents.max())) != size:  # keep the label honest: rescale into the bin
        lo, hi = SIZE_LIMITS_M[size]
        target = np.clip(mesh.extents.max(), lo + 0.005, hi - 0.005)
        mesh.apply_scale(target / mesh.extents.max())
    mass_g = float(np.clip(density * mesh.volume * 1000.0, 20.0, 1500.0))
    name = f"{prefix}{kind}_{size}_{index:02d}"
    return SynthObject(name, kind, category, size, round(mass_g, 1), mesh)


def library(
    per_cell: int,
    seed: int,
    *,
    limit: int | None = None,
    avoid: Sequence[Surface] = (),
    min_chamfer_m: float = 0.0,
    prefix: str = "",
    stretch: float = 0.0,
    max_attempts: int = 50,
) -> list[SynthObject]:
    """``per_cell`` objects for every category x size cell, at most ``limit`` of them.

    A limit keeps the first objects in (index, size, category) order, so that a small library
    still spans every category before it repeats a cell. ``avoid`` holds surfaces
    (``mesh.compare.surface``) of objects the library must not repeat: an object whose
    Chamfer distance to any of them is under ``min_chamfer_m`` is drawn again with other shape
    parameters (same kind), up to ``max_attempts`` times; its ``nearest_avoided_m`` records
    the distance to the closest avoided object. ``prefix`` and
    ``stretch`` go to :func:`make_object`."""
    from aria2mesh.mesh.compare import nearest_m, surface

    cells = [(i, s, c) for i in range(per_cell) for s in SIZES for c in CATEGORIES][:limit]
    order = sorted(cells, key=lambda k: (CATEGORIES.index(k[2]), SIZES.index(k[1]), k[0]))
    out = []
    for i, s, c in order:
        for attempt in range(max_attempts):
            obj = make_object(c, s, i, seed, attempt=attempt, prefix=prefix, stretch=stretch)
            if not avoid:
                break
            nearest = nearest_m(avoid, surface(obj.mesh))
            if nearest >= min_chamfer_m:
                obj = dataclasses.replace(obj, nearest_avoided_m=nearest)
                break
        else:
            raise InputError(
                f"{c} {s} #{i}: no shape {min_chamfer_m * 1000:.1f} mm from every avoided "
                f"object in {max_attempts} draws; lower min_chamfer_m"
            )
        out.append(obj)
    return out


def scene_surfaces(folders: Sequence[Path]) -> dict[str, Surface]:
    """Surfaces of every mesh-backed object in the scene directories under ``folders`` (the
    source meshes of e.g. a benchmark's library, in the frame :func:`make_object` uses)."""
    from aria2mesh.io.scene_source import read_scene_source
    from aria2mesh.mesh.compare import surface
    from aria2mesh.mesh.load import load_mesh

    out = {}
    for folder in folders:
        scenes = [folder] if (folder / "scene.json").is_file() else sorted(folder.glob("*/scene.json"))
        if not scenes:
            raise InputError(f"{folder}: no scene directories (scene.json) to avoid")
        for scene_dir in (p if p.is_dir() else p.parent for p in scenes):
            for spec in read_scene_source(scene_dir).objects:
                if spec.mesh is not None:
                    out[spec.name] = surface(load_mesh(spec.mesh))
    return out
