"""Convex decomposition with CoACD, cached on disk by the content hash of mesh and parameters."""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from aria2mesh.io.atomic import atomic_path


@dataclass(frozen=True)
class CoacdParams:
    """CoACD settings. The defaults trade a little concavity error for speed on 2 cores."""

    threshold: float = 0.08
    max_convex_hull: int = 12
    resolution: int = 1000
    mcts_iterations: int = 60
    mcts_nodes: int = 10
    mcts_max_depth: int = 2
    max_ch_vertex: int = 64
    seed: int = 0


def cache_key(mesh: trimesh.Trimesh, params: CoacdParams) -> str:
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(mesh.vertices, dtype=np.float64).tobytes())
    h.update(np.ascontiguousarray(mesh.faces, dtype=np.int64).tobytes())
    h.update(json.dumps(dataclasses.asdict(params), sort_keys=True).encode())
    return h.hexdigest()


def _canonical(vertices: np.ndarray, faces: np.ndarray) -> trimesh.Trimesh:
    """A part as float64 vertices without negative zeros and int64 faces, unprocessed."""
    return trimesh.Trimesh(np.asarray(vertices, np.float64) + 0.0, np.asarray(faces, np.int64), process=False)


def decompose(
    mesh: trimesh.Trimesh, params: CoacdParams, cache_dir: Path | None
) -> tuple[list[trimesh.Trimesh], bool]:
    """Convex parts of a watertight mesh, and whether they came from the cache."""
    key = cache_key(mesh, params)
    cached = cache_dir / f"{key}.npz" if cache_dir is not None else None
    if cached is not None and cached.is_file():
        with np.load(cached) as npz:
            n = int(npz["count"])
            return [_canonical(npz[f"v{i}"], npz[f"f{i}"]) for i in range(n)], True
    if mesh.is_convex:
        parts = [mesh.convex_hull]
    else:
        import coacd

        coacd.set_log_level("error")
        raw = coacd.run_coacd(
            coacd.Mesh(mesh.vertices, mesh.faces),
            threshold=params.threshold,
            max_convex_hull=params.max_convex_hull,
            preprocess_mode="off",  # the input is already watertight
            resolution=params.resolution,
            mcts_iterations=params.mcts_iterations,
            mcts_nodes=params.mcts_nodes,
            mcts_max_depth=params.mcts_max_depth,
            max_ch_vertex=params.max_ch_vertex,
            seed=params.seed,
        )
        parts = [trimesh.Trimesh(v, f, process=True).convex_hull for v, f in raw]
    # The same arrays, built the same way, whether computed now or read from the cache: a warm
    # build writes the same bytes as a cold one.
    parts = [_canonical(p.vertices, p.faces) for p in parts]
    if cached is not None:
        with atomic_path(cached) as tmp, open(tmp, "wb") as f:
            arrays = {"count": np.array(len(parts))}
            for i, p in enumerate(parts):
                arrays[f"v{i}"], arrays[f"f{i}"] = p.vertices, p.faces
            np.savez(f, **arrays)  # pyright: ignore[reportArgumentType]  # numpy's stub: **arrays could name allow_pickle
    return parts, False
