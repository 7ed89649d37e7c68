"""Hand-object metrics of a grasp at closure, against the watertight object mesh.

Per grasp (the posed canonical hand, from the grasp itself):

- fingertip-contact error: 1/2 (|d_thumb| + min over the other fingers |d_f|), d = signed
  distance of a fingertip landmark to the object surface;
- intersection: any hand vertex deeper than 1 mm inside the object;
- penetration depth: the deepest hand vertex (intersecting grasps only);
- miss distance: the closest hand vertex's distance to the surface (non-intersecting only);
- penetration volume: the object's volume inside the (wrist-capped) hand mesh, in % of the
  object's volume (the hand's interior is sampled on a 3 mm grid at rest and skinned along).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from scipy.spatial import cKDTree

from aria2mesh.bench.sdf import MeshSDF
from aria2mesh.io.canonical_hand import CanonicalHand
from aria2mesh.sim.lbs import pose_hand

INTERSECT_TOL_M = 0.001
TIP_ROWS = (4, 8, 12, 16, 20)  # OpenPose rows of the thumb, index, middle, ring, pinky tips


@dataclass(frozen=True)
class GraspMetrics:
    contact_error_m: float
    intersecting: bool
    penetration_depth_m: float | None
    miss_distance_m: float | None
    penetration_volume_pct: float


def capped_faces(hand: CanonicalHand) -> tuple[np.ndarray, np.ndarray]:
    """Hand faces with the open wrist closed by a fan to one extra vertex (appended last), and the
    ids of the wrist-ring vertices whose mean that vertex is."""
    faces = hand["faces"]
    edges = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    uniq, counts = np.unique(edges, axis=0, return_counts=True)
    boundary = {tuple(e) for e in uniq[counts == 1]}
    directed = [
        (a, b)
        for f in faces
        for a, b in ((f[0], f[1]), (f[1], f[2]), (f[2], f[0]))
        if tuple(sorted((a, b))) in boundary
    ]
    centre = len(hand["rest_vertices"])
    fan = np.array([[b, a, centre] for a, b in directed])
    return np.vstack([faces, fan]), np.unique(np.array(directed))


class MetricComputer:
    """Metrics for many grasps of one object (world frame of the object at rest)."""

    def __init__(
        self,
        hand: CanonicalHand,
        mesh: trimesh.Trimesh,
        sdf: MeshSDF | None = None,
        volume_pitch: float = 0.003,
    ) -> None:
        self.hand, self.mesh = hand, mesh
        self.sdf = sdf or MeshSDF(mesh)
        self.pitch = volume_pitch
        self.volume = float(mesh.volume)
        # The hand's interior, sampled once at rest and carried along by skinning: each sample
        # takes the weights of its nearest rest vertex.
        faces, ring = capped_faces(hand)
        rest = hand["rest_vertices"]
        closed = trimesh.Trimesh(np.vstack([rest, rest[ring].mean(0)]), faces, process=False)
        grid = closed.voxelized(volume_pitch)
        assert grid is not None  # the default ("subdivide") voxelizer always makes one
        self.interior = grid.fill().points
        nearest = cKDTree(rest).query(self.interior)[1]
        self.interior_weights = hand["lbs_weights"][nearest]

    def __call__(
        self, wrist_rot: np.ndarray, wrist_pos: np.ndarray, fingers: np.ndarray
    ) -> list[GraspMetrics]:
        posed = pose_hand(self.hand, wrist_rot, fingers, wrist_pos)
        interior = posed.skin(self.interior, self.interior_weights)
        results = []
        for b in range(len(wrist_pos)):
            verts, lm = posed.vertices[b], posed.landmarks[b]
            d_tips = self.sdf(lm[list(TIP_ROWS)])
            error = 0.5 * (abs(d_tips[0]) + np.abs(d_tips[1:]).min())
            d_verts = self.sdf(verts)
            deepest = float(d_verts.min())
            intersecting = deepest < -INTERSECT_TOL_M
            volume_pct = 0.0
            if intersecting:
                inside = self.sdf(interior[b]) < 0.0
                volume_pct = float(inside.sum() * self.pitch**3 / self.volume * 100.0)
            results.append(
                GraspMetrics(
                    float(error),
                    bool(intersecting),
                    -deepest if intersecting else None,
                    None if intersecting else max(deepest, 0.0),
                    volume_pct,
                )
            )
        return results
