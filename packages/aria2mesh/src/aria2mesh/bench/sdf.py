"""A sampled signed-distance field of a watertight mesh (negative inside), for fast queries."""

from __future__ import annotations

import numpy as np
import trimesh
from scipy import ndimage


class MeshSDF:
    """Signed distance on a voxel grid (``pitch`` m, ``margin`` m around the mesh), trilinear.

    Built from the mesh's filled voxelisation with Euclidean distance transforms; accurate to
    about half a voxel, which is what grasp synthesis and hand-object metrics need. Points
    outside the grid get their distance to the grid box plus the boundary value.
    """

    def __init__(self, mesh: trimesh.Trimesh, pitch: float = 0.002, margin: float = 0.03) -> None:
        self.pitch = pitch
        lo = mesh.bounds[0] - margin
        shape = np.ceil((mesh.bounds[1] + margin - lo) / pitch).astype(int) + 1
        self.origin, self.shape = lo, shape
        grid = mesh.voxelized(pitch)
        assert grid is not None  # the default ("subdivide") voxelizer always makes one
        vox = grid.fill()
        inside = np.zeros(shape, dtype=bool)
        idx = np.round((vox.points - lo) / pitch).astype(int)
        ok = ((idx >= 0) & (idx < shape)).all(1)
        inside[tuple(idx[ok].T)] = True
        outside_d = ndimage.distance_transform_edt(~inside) * pitch
        inside_d = ndimage.distance_transform_edt(inside) * pitch
        # Zero crossing half a voxel from the boundary voxels on either side.
        self.values = np.where(inside, -(inside_d - 0.5 * pitch), outside_d - 0.5 * pitch)

    def __call__(self, points: np.ndarray) -> np.ndarray:
        shape = points.shape[:-1]
        p = points.reshape(-1, 3)
        coords = ((p - self.origin) / self.pitch).T
        d = ndimage.map_coordinates(self.values, coords, order=1, mode="nearest")
        hi = self.origin + (self.shape - 1) * self.pitch
        outside = np.linalg.norm(np.maximum(self.origin - p, 0) + np.maximum(p - hi, 0), axis=1)
        return (d + outside).reshape(shape)
