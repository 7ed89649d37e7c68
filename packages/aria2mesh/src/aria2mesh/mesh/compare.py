"""How alike two object meshes are: the symmetric Chamfer distance in the objects' own frames.

Used to keep a training library disjoint from a benchmark's. Both meshes sit in the frame every
asset uses (z up, base on z = 0), centred on their centroids in x and y. The distance is the
mean distance from 1000 points sampled on one surface to the other surface, averaged over both
directions and minimised over turns about z (objects rest on the table in any heading). The
other surface is represented by a dense sample (one point per mm², at most 200,000), so a
shape compared with itself measures about 0.3 mm, not 0.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import trimesh
from scipy.spatial import cKDTree

DENSITY_PER_M2 = 1e6  # dense samples per square metre of surface (1 per mm²)
MAX_DENSE = 200_000


@dataclass(frozen=True)
class Surface:
    """Samples of one mesh for :func:`chamfer_m`: ``queries`` (N, 3) and a tree of dense points."""

    queries: np.ndarray
    dense: cKDTree


def _centred(mesh: trimesh.Trimesh, points: np.ndarray) -> np.ndarray:
    return np.asarray(points, float) - [*mesh.centroid[:2], mesh.bounds[0, 2]]


def surface(mesh: trimesh.Trimesh, queries: int = 1000, seed: int = 0) -> Surface:
    dense = int(np.clip(mesh.area * DENSITY_PER_M2, 5 * queries, MAX_DENSE))
    q = trimesh.sample.sample_surface(mesh, queries, seed=seed)[0]
    d = trimesh.sample.sample_surface(mesh, dense, seed=seed + 1)[0]
    return Surface(_centred(mesh, q), cKDTree(_centred(mesh, d)))


def chamfer_m(a: Surface, b: Surface, turns: int = 12, queries: int | None = None) -> float:
    """Symmetric mean Chamfer distance in metres, the smallest over ``turns`` headings of b;
    ``queries`` uses only the first that many query points (a quick estimate)."""
    qa, qb = a.queries[:queries], b.queries[:queries]
    best = np.inf
    for angle in np.arange(turns) * 2 * np.pi / turns:
        c, s = np.cos(angle), np.sin(angle)
        turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])  # b turned by angle about z
        d_ba = np.mean(a.dense.query(qb @ turn.T)[0])
        d_ab = np.mean(b.dense.query(qa @ turn)[0])  # a turned back: the same relative pose
        best = min(best, 0.5 * (d_ab + d_ba))
    return float(best)


def nearest_m(surfaces: Sequence[Surface], b: Surface) -> float:
    """The smallest Chamfer distance from ``b`` to any of ``surfaces``. A 100-point estimate of
    each (its error is a few per cent) picks the candidates: only those estimated under twice
    the smallest estimate are measured in full."""
    estimates = [chamfer_m(a, b, queries=100) for a in surfaces]
    cutoff = 2 * min(estimates)
    return min(chamfer_m(a, b) for a, e in zip(surfaces, estimates, strict=True) if e <= cutoff)
