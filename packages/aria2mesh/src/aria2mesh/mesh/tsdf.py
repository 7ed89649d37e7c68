"""Reconstructing an object from masked RGB-D views with known poses: TSDF fusion + marching cubes.

Each view votes on a voxel grid around the object: voxels near the object's observed surface get
the truncated signed distance (positive in front), voxels seen *through* (in front of any other
surface) are free space. Voxels no view has seen are behind the surfaces, so they count as inside,
and everything below the fitted table plane is free: the surface closes on the table as the
object's base. Marching cubes then gives a closed mesh in the world frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from PIL import Image
from skimage.measure import marching_cubes

from aria2mesh.errors import InputError
from aria2mesh.io.scene_source import ViewSpec
from aria2mesh.mesh.align import fit_table_plane


@dataclass(frozen=True)
class LoadedView:
    depth: np.ndarray  # (H, W) metres, 0 = invalid
    mask: np.ndarray  # (H, W) object ids
    K: np.ndarray
    T_world_camera: np.ndarray


def load_view(view: ViewSpec) -> LoadedView:
    try:
        depth = np.asarray(Image.open(view.depth), dtype=np.float64) * view.depth_scale
        mask = np.asarray(Image.open(view.mask))
    except (OSError, ValueError) as exc:
        raise InputError(f"{view.depth.parent}: cannot read view images ({exc})") from None
    if depth.shape != mask.shape[:2]:
        raise InputError(f"{view.mask}: mask size {mask.shape[:2]} differs from depth size {depth.shape}")
    return LoadedView(depth, mask.astype(np.int64), view.K, view.T_world_camera)


def backproject(view: LoadedView, select: np.ndarray) -> np.ndarray:
    """World points (N, 3) of the valid depth pixels where ``select`` is true."""
    v, u = np.nonzero(select & (view.depth > 0))
    z = view.depth[v, u]
    k = view.K
    cam = np.stack([(u - k[0, 2]) * z / k[0, 0], (v - k[1, 2]) * z / k[1, 1], z], 1)
    return cam @ view.T_world_camera[:3, :3].T + view.T_world_camera[:3, 3]


def object_points(views: list[LoadedView], mask_id: int) -> np.ndarray:
    return np.concatenate([backproject(v, v.mask == mask_id) for v in views])


def table_plane(
    views: list[LoadedView], near: np.ndarray, radius: float, seed: int = 0
) -> tuple[np.ndarray, float]:
    """Plane (n pointing up toward the cameras, d) fitted to non-object points near ``near``."""
    pts = np.concatenate([backproject(v, v.mask == 0) for v in views])
    pts = pts[np.linalg.norm(pts[:, :2] - near[:2], axis=1) < radius]
    n, d = fit_table_plane(pts, np.random.default_rng(seed))
    cam = views[0].T_world_camera[:3, 3]
    if n @ cam + d < 0:
        n, d = -n, -d
    return n, d


def reconstruct_object(
    view_specs: list[ViewSpec],
    mask_id: int,
    name: str,
    voxel: float = 0.002,
    truncation_voxels: float = 3.0,
) -> trimesh.Trimesh:
    """A closed mesh (world frame, metres) of the pixels labelled ``mask_id`` in the views."""
    views = [load_view(v) for v in view_specs]
    pts = object_points(views, int(mask_id))
    if len(pts) < 50:
        raise InputError(
            f"{name}: mask {mask_id} is empty or nearly so in every view ({len(pts)} depth points)"
        )
    centre = np.median(pts, 0)
    extent = np.percentile(np.linalg.norm(pts - centre, axis=1), 99)
    n, d = table_plane(views, centre, 3 * extent + 0.05)
    lo = pts.min(0) - 4 * voxel - 0.01
    hi = pts.max(0) + 4 * voxel + 0.01
    shape = np.ceil((hi - lo) / voxel).astype(int) + 1
    if np.prod(shape) > 40_000_000:
        raise InputError(
            f"{name}: object too large for a {voxel * 1e3:.1f} mm grid ({shape.tolist()} voxels)"
        )
    axes = [lo[i] + voxel * np.arange(shape[i]) for i in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    trunc = truncation_voxels * voxel
    tsdf = np.zeros(len(grid))
    weight = np.zeros(len(grid))
    for view in views:
        t_cw = np.linalg.inv(view.T_world_camera)
        cam = grid @ t_cw[:3, :3].T + t_cw[:3, 3]
        z = cam[:, 2]
        ok = z > 1e-6
        u = np.full(len(grid), -1)
        v = np.full(len(grid), -1)
        u[ok] = np.round(view.K[0, 0] * cam[ok, 0] / z[ok] + view.K[0, 2]).astype(int)
        v[ok] = np.round(view.K[1, 1] * cam[ok, 1] / z[ok] + view.K[1, 2]).astype(int)
        h, w = view.depth.shape
        inside = ok & (u >= 0) & (u < w) & (v >= 0) & (v < h)
        idx = np.nonzero(inside)[0]
        d_obs = view.depth[v[idx], u[idx]]
        is_obj = view.mask[v[idx], u[idx]] == mask_id
        valid = d_obs > 0
        sdf = d_obs - z[idx]
        near_surface = valid & is_obj & (sdf > -trunc)
        free = valid & ~is_obj & (sdf > 0.5 * voxel)  # seen through: in front of another surface
        sel = idx[near_surface]
        tsdf[sel] += np.clip(sdf[near_surface] / trunc, -1, 1)
        weight[sel] += 1
        tsdf[idx[free]] += 1.0
        weight[idx[free]] += 1
    field = np.where(weight > 0, tsdf / np.maximum(weight, 1), -1.0)
    field[grid @ n + d < 0.5 * voxel] = 1.0  # under the table (to within half a voxel): free
    volume = field.reshape(*shape)
    volume = np.pad(volume, 1, constant_values=1.0)
    verts, faces, _, _ = marching_cubes(volume, level=0.0, spacing=(voxel, voxel, voxel))
    mesh = trimesh.Trimesh(verts + lo - voxel, faces[:, ::-1], process=True)
    parts = mesh.split(only_watertight=False)
    if not len(parts):
        raise InputError(f"{name}: reconstruction produced no surface")
    mesh = max(parts, key=lambda m: abs(m.volume) if m.is_watertight else 0)
    mesh.fix_normals()
    return mesh
