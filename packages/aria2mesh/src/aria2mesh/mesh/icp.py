"""Refining a mesh's scale and pose against observed depth points: ICP with a similarity transform."""

from __future__ import annotations

import numpy as np
import trimesh
from scipy.spatial import cKDTree


def umeyama(src: np.ndarray, dst: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """Scale s, rotation R, translation t minimising |s R src + t - dst|^2 (Umeyama 1991)."""
    mu_s, mu_d = src.mean(0), dst.mean(0)
    a, b = src - mu_s, dst - mu_d
    cov = b.T @ a / len(src)
    u, sig, vt = np.linalg.svd(cov)
    sign = np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt))])
    r = u @ sign @ vt
    s = float(np.trace(np.diag(sig) @ sign) / (a * a).sum(1).mean())
    return s, r, mu_d - s * r @ mu_s


def icp_similarity(
    mesh: trimesh.Trimesh,
    observed: np.ndarray,
    *,
    iterations: int = 40,
    samples: int = 4000,
    trim: float = 0.9,
    seed: int = 0,
) -> tuple[np.ndarray, float]:
    """4x4 similarity transform taking the mesh onto the observed (partial) points, and the final
    RMS distance (m). Each observed point pairs with its nearest model point; the worst 10 % of
    pairs are dropped each round, so clutter at the mask border does not pull the fit."""
    rng = np.random.default_rng(seed)
    model, _ = trimesh.sample.sample_surface_even(mesh, samples, seed=int(rng.integers(1 << 31)))
    obs = observed if len(observed) <= 20000 else observed[rng.choice(len(observed), 20000, replace=False)]
    total = np.eye(4)
    rms = np.inf
    for _ in range(iterations):
        current = model @ total[:3, :3].T + total[:3, 3]
        dist, nearest = cKDTree(current).query(obs)
        assert isinstance(dist, np.ndarray)  # (M, 3) queries give (M,) arrays
        assert isinstance(nearest, np.ndarray)
        keep = dist <= np.quantile(dist, trim)
        s, r, t = umeyama(current[nearest[keep]], obs[keep])
        step = np.eye(4)
        step[:3, :3], step[:3, 3] = s * r, t
        total = step @ total
        new_rms = float(np.sqrt((dist[keep] ** 2).mean()))
        if abs(rms - new_rms) < 1e-7:
            break
        rms = new_rms
    return total, rms
