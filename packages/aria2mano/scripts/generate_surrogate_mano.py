"""Generate the open surrogate MANO hand (right + mirrored left) in the MANO pickle schema.

Deterministic: the hand is an implicit surface (smooth union of round cones and ellipsoids
around a designed adult skeleton), meshed with marching cubes, cut open at the wrist with a
16-edge ring, and decimated to MANO's exact 778 vertices / 1538 faces. Skinning weights come
from part labels blended along the kinematic chain; the joint regressor reproduces the designed
joints exactly from nearby vertices; the 10 shape components are named displacement fields.

Run from the repository root with the pinned extra (``pip install -e packages/aria2mano[generate]``):

    python packages/aria2mano/scripts/generate_surrogate_mano.py [--out DIR]

Writes packages/aria2mano/src/aria2mano/data/SURROGATE_MANO_{RIGHT,LEFT}.pkl.
"""

from __future__ import annotations

import argparse
import pickle
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pymeshlab
import scipy.optimize
import scipy.sparse
import torch
import trimesh
from skimage.measure import marching_cubes

from aria2mano.geometry.rotations import matrix_from_euler_xyz, matrix_to_axis_angle
from aria2mano.hand.anatomy import LIMITS_DEG, anatomy_frames
from aria2mano.hand.landmarks import MANO_PARENTS, TIP_VERTEX_IDS

OUT_DIR = Path(__file__).resolve().parents[1] / "src" / "aria2mano" / "data"
N_VERTS, N_FACES, WRIST_RING = 778, 1538, 16
SEED = 0

# --- the designed skeleton (right hand, MANO frame: fingers toward -x, palm facing -y) ----------

WRIST = np.array([0.0957, 0.0064, 0.0062])


@dataclass(frozen=True)
class Digit:
    name: str
    joints: tuple[int, int, int]  # MANO ids, proximal to distal
    base: tuple[float, float, float]  # MCP (CMC for the thumb), metres
    direction: tuple[float, float, float]  # unnormalised bone direction
    lengths: tuple[float, float, float]  # proximal, middle, distal (to the skin at the tip)
    radii: tuple[float, float, float, float]  # at the three joints and the tip


DIGITS = (
    Digit(
        "index",
        (1, 2, 3),
        (0.0086, 0.0040, 0.0262),
        (-1.0, -0.02, 0.07),
        (0.0415, 0.0245, 0.0215),
        (0.0093, 0.0085, 0.0077, 0.0068),
    ),
    Digit(
        "middle",
        (4, 5, 6),
        (0.0047, 0.0052, 0.0052),
        (-1.0, -0.02, 0.0),
        (0.0445, 0.0280, 0.0235),
        (0.0097, 0.0089, 0.0080, 0.0070),
    ),
    Digit(
        "ring",
        (10, 11, 12),
        (0.0122, 0.0038, -0.0155),
        (-1.0, -0.03, -0.07),
        (0.0415, 0.0265, 0.0225),
        (0.0090, 0.0082, 0.0074, 0.0066),
    ),
    Digit(
        "pinky",
        (7, 8, 9),
        (0.0232, -0.0004, -0.0340),
        (-1.0, -0.04, -0.20),
        (0.0330, 0.0195, 0.0195),
        (0.0081, 0.0073, 0.0066, 0.0060),
    ),
    Digit(
        "thumb",
        (13, 14, 15),
        (0.0720, -0.0060, 0.0300),
        (-0.70, -0.12, 0.70),
        (0.0380, 0.0320, 0.0285),
        (0.0150, 0.0110, 0.0098, 0.0086),
    ),
)
# The thumb bends a little toward the palm and the index finger along its chain.
THUMB_CURVE = ((-0.70, -0.12, 0.70), (-0.80, -0.16, 0.57), (-0.85, -0.16, 0.50))


def skeleton() -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """Rest joints (16, 3), tip points (5, 3) in (thumb, index, middle, ring, pinky) order,
    and per digit the four chain points (joint, joint, joint, tip)."""
    joints = np.zeros((16, 3))
    joints[0] = WRIST
    chains: dict[str, np.ndarray] = {}
    for d in DIGITS:
        pts = [np.array(d.base)]
        for k in range(3):
            direction = np.array(THUMB_CURVE[k] if d.name == "thumb" else d.direction)
            pts.append(pts[-1] + d.lengths[k] * direction / np.linalg.norm(direction))
        chains[d.name] = np.array(pts)
        joints[list(d.joints)] = chains[d.name][:3]
    tips = np.array([chains[n][3] for n in ("thumb", "index", "middle", "ring", "pinky")])
    return joints, tips, chains


# --- implicit surface ---------------------------------------------------------------------------


def round_cone(p: np.ndarray, a: np.ndarray, b: np.ndarray, ra: float, rb: float) -> np.ndarray:
    """Approximate distance to a cone of radius ra at a and rb at b with spherical ends."""
    ab = b - a
    t = np.clip(((p - a) @ ab) / (ab @ ab), 0.0, 1.0)
    closest = a + t[:, None] * ab
    return np.linalg.norm(p - closest, axis=1) - (ra + (rb - ra) * t)


def ellipsoid(p: np.ndarray, centre: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Distance-like field of an axis-aligned ellipsoid (exact on the surface)."""
    q = (p - centre) / radii
    k = np.linalg.norm(q, axis=1)
    return (k - 1.0) * radii.min()


def smooth_min(a: np.ndarray, b: np.ndarray, k: float) -> np.ndarray:
    h = np.clip(0.5 + 0.5 * (b - a) / k, 0.0, 1.0)
    return b + (a - b) * h - k * h * (1.0 - h)


def part_fields(p: np.ndarray, chains: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Distance-like fields of each body part; keys name the MANO joint driving the part."""
    fields: dict[str, np.ndarray] = {}
    # Palm: flattened round cones along the metacarpals, a back-of-hand slab and the wrist stub.
    flat = np.array([1.0, 1.45, 1.0])  # squash in y: thinner than wide

    def flat_cone(a: np.ndarray, b: np.ndarray, ra: float, rb: float) -> np.ndarray:
        """Round cone with radii ra, rb across the palm and ra/1.45, rb/1.45 through it."""
        return round_cone(p * flat, a * flat, b * flat, ra, rb)

    palm = None
    for name in ("index", "middle", "ring", "pinky"):
        mcp = chains[name][0]
        base = WRIST + np.array([-0.012, 0.0, 0.55 * (mcp[2] - WRIST[2])])
        f = flat_cone(base, mcp, 0.0150, 0.0118)
        palm = f if palm is None else smooth_min(palm, f, 0.012)
    pad = ellipsoid(p, np.array([0.040, -0.004, -0.010]), np.array([0.036, 0.011, 0.024]))
    palm = smooth_min(palm, pad, 0.008)
    stub = flat_cone(
        WRIST + np.array([-0.006, 0.0, -0.002]), WRIST + np.array([0.045, 0.0, -0.002]), 0.0270, 0.0260
    )
    fields["0"] = smooth_min(palm, stub, 0.012)
    # Thenar eminence moves with the thumb CMC.
    thumb = chains["thumb"]
    fields["13_thenar"] = ellipsoid(
        p,
        0.55 * thumb[0] + 0.45 * thumb[1] + np.array([0.004, -0.004, -0.008]),
        np.array([0.024, 0.013, 0.017]),
    )
    for d in DIGITS:
        pts = chains[d.name]
        for k in range(3):
            a, b = pts[k], pts[k + 1]
            rb = d.radii[k + 1]
            if k == 2:  # the tip surface sits at the chain end point
                b = b - rb * (b - a) / np.linalg.norm(b - a)
            fields[str(d.joints[k])] = round_cone(p, a, b, d.radii[k], rb)
    return fields


def hand_field(p: np.ndarray, chains: dict[str, np.ndarray]) -> np.ndarray:
    f = part_fields(p, chains)
    d = smooth_min(f["0"], f["13_thenar"], 0.010)
    for dg in DIGITS:
        finger = f[str(dg.joints[0])]
        for j in dg.joints[1:]:
            finger = smooth_min(finger, f[str(j)], 0.002)
        d = smooth_min(d, finger, 0.010 if dg.name == "thumb" else 0.005)
    return d


# --- meshing ------------------------------------------------------------------------------------


def closed_surface(chains: dict[str, np.ndarray], step: float = 0.0012) -> trimesh.Trimesh:
    lo = np.array([-0.115, -0.040, -0.075])
    hi = np.array([0.150, 0.040, 0.135])
    axes = [np.arange(lo[i], hi[i], step) for i in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    values = hand_field(grid, chains).reshape(*[len(a) for a in axes])
    verts, faces, _, _ = marching_cubes(values, level=0.0, spacing=(step, step, step))
    mesh = trimesh.Trimesh(verts + lo, faces, process=True)
    mesh = max(mesh.split(only_watertight=False), key=lambda m: len(m.faces))
    mesh.fix_normals()
    return mesh


def meshlab(mesh: trimesh.Trimesh) -> pymeshlab.MeshSet:
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(mesh.vertices, mesh.faces))
    return ms


def from_meshlab(ms: pymeshlab.MeshSet) -> trimesh.Trimesh:
    m = ms.current_mesh()
    return trimesh.Trimesh(m.vertex_matrix(), m.face_matrix(), process=False)


def open_wrist(mesh: trimesh.Trimesh, x_cut: float, band: float) -> trimesh.Trimesh:
    """Cut the forearm stub at x = x_cut and bridge to an exact 16-vertex ring on the plane."""
    section = mesh.section(plane_origin=[x_cut, 0, 0], plane_normal=[1, 0, 0])
    loop = max(section.discrete, key=len)[:, :]  # ordered closed polyline (k, 3)
    seg = np.linalg.norm(np.diff(loop, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    # Start the ring at the back of the hand (max y) so the ordering is reproducible.
    start = arc[np.argmax(loop[:, 1])]
    samples = (start + arc[-1] * np.arange(WRIST_RING) / WRIST_RING) % arc[-1]
    ring = np.stack([np.interp(samples, arc, loop[:, i]) for i in range(3)], 1)

    keep = ~(mesh.vertices[mesh.faces][:, :, 0] > x_cut - band).any(1)
    inner = trimesh.Trimesh(mesh.vertices, mesh.faces[keep], process=False)
    inner.remove_unreferenced_vertices()
    inner = max(inner.split(only_watertight=False), key=lambda m: len(m.faces))
    edges = inner.edges_sorted
    uniq, counts = np.unique(edges, axis=0, return_counts=True)
    boundary = uniq[counts == 1]
    chain = _order_loop(boundary)
    verts = np.vstack([inner.vertices, ring])
    ring_ids = np.arange(len(inner.vertices), len(verts))
    faces = np.vstack([inner.faces, _bridge(verts, chain, ring_ids)])
    out = trimesh.Trimesh(verts, faces, process=False)
    out.fix_normals()
    return out


def _order_loop(edges: np.ndarray) -> np.ndarray:
    nbrs: dict[int, list[int]] = {}
    for a, b in edges:
        nbrs.setdefault(int(a), []).append(int(b))
        nbrs.setdefault(int(b), []).append(int(a))
    start = min(nbrs)
    loop, prev, cur = [start], -1, start
    while True:
        nxt = next(n for n in nbrs[cur] if n != prev)
        if nxt == start:
            break
        loop.append(nxt)
        prev, cur = cur, nxt
    if len(loop) != len(edges):
        raise RuntimeError("the wrist boundary is not a single loop")
    return np.array(loop)


def _bridge(verts: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Triangulate the band between two closed loops by always advancing the shorter diagonal."""
    pa, pb = verts[a], verts[b]

    # Orient both loops the same way around the x axis and align their starts.
    def angle(p: np.ndarray) -> np.ndarray:
        c = p.mean(0)
        return np.unwrap(np.arctan2(p[:, 2] - c[2], p[:, 1] - c[1]))

    if (angle(pa)[-1] - angle(pa)[0]) * (angle(pb)[-1] - angle(pb)[0]) < 0:
        b, pb = b[::-1], pb[::-1]
    shift = int(np.argmin(np.linalg.norm(pb - pa[0], axis=1)))
    b, pb = np.roll(b, -shift), np.roll(pb, -shift, axis=0)
    i = j = 0
    faces = []
    while i < len(a) or j < len(b):
        ai, an = a[i % len(a)], a[(i + 1) % len(a)]
        bj, bn = b[j % len(b)], b[(j + 1) % len(b)]
        advance_a = j >= len(b) or (
            i < len(a) and np.linalg.norm(verts[an] - verts[bj]) < np.linalg.norm(verts[ai] - verts[bn])
        )
        if advance_a:
            faces.append([ai, an, bj])
            i += 1
        else:
            faces.append([ai, bn, bj])
            j += 1
    return np.array(faces)


def decimate_exact(mesh: trimesh.Trimesh, faces: int) -> trimesh.Trimesh:
    ms = meshlab(mesh)
    ms.meshing_decimation_quadric_edge_collapse(
        targetfacenum=faces,
        preserveboundary=True,
        boundaryweight=10.0,
        preservenormal=True,
        preservetopology=True,
        optimalplacement=True,
        planarquadric=True,
        qualitythr=0.5,
    )
    out = from_meshlab(ms)
    if len(out.faces) != faces:
        raise RuntimeError(f"decimation reached {len(out.faces)} faces, wanted {faces}")
    return out


def build_mesh(chains: dict[str, np.ndarray]) -> trimesh.Trimesh:
    closed = closed_surface(chains)
    # A first decimation evens out marching-cube triangles. (pymeshlab's isotropic remeshing
    # would be nicer but its output depends on memory layout, so it is not reproducible.)
    ms = meshlab(closed)
    ms.meshing_decimation_quadric_edge_collapse(
        targetfacenum=12000, preservetopology=True, optimalplacement=True, planarquadric=True, qualitythr=0.5
    )
    fine = from_meshlab(ms)
    opened = open_wrist(fine, x_cut=WRIST[0] + 0.010, band=0.003)
    mesh = decimate_exact(opened, N_FACES)
    boundary = np.unique(mesh.edges_sorted, axis=0, return_counts=True)[1] == 1
    if len(mesh.vertices) != N_VERTS or boundary.sum() != WRIST_RING:
        raise RuntimeError(f"got {len(mesh.vertices)} vertices, {boundary.sum()} boundary edges")
    return mesh


# --- vertex order, skinning, regressor, shape space ------------------------------------------------


def order_vertices(mesh: trimesh.Trimesh, chains: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Sort vertices along -x (wrist first), then move the tip vertices to MANO's ids."""
    v = mesh.vertices
    order = np.lexsort((v[:, 2], v[:, 1], -v[:, 0]))
    v, remap = v[order], np.argsort(order)
    faces = remap[mesh.faces]
    for name, want in zip(("thumb", "index", "middle", "ring", "pinky"), TIP_VERTEX_IDS, strict=True):
        chain = chains[name]
        direction = (chain[3] - chain[2]) / np.linalg.norm(chain[3] - chain[2])
        near = np.linalg.norm(v - chain[3], axis=1) < 0.012
        score = np.where(near, (v - chain[2]) @ direction, -np.inf)
        got = int(np.argmax(score))
        perm = np.arange(len(v))
        perm[[got, want]] = perm[[want, got]]
        v = v[perm]
        faces = np.argsort(perm)[faces]
    # Outward winding, consistent with MANO.
    m = trimesh.Trimesh(v, faces, process=False)
    m.fix_normals()
    return np.asarray(m.vertices), np.asarray(m.faces)


def _smoothstep(s: np.ndarray, width: float) -> np.ndarray:
    t = np.clip((s + width) / (2 * width), 0.0, 1.0)
    return t * t * (3 - 2 * t)


def skinning_weights(
    verts: np.ndarray, faces: np.ndarray, joints: np.ndarray, chains: dict[str, np.ndarray]
) -> np.ndarray:
    """(778, 16): each vertex belongs to the palm or one digit's chain; along the chain the
    weight passes from bone to bone with a smoothstep across every joint; then mesh-smoothed."""
    fields = part_fields(verts, chains)
    keys = list(fields)
    label = np.array(keys)[np.argmin(np.stack([fields[k] for k in keys]), 0)]
    digit_of = {str(j): d for d in DIGITS for j in d.joints}
    w = np.zeros((len(verts), 16))
    blend = 0.005
    for i, key in enumerate(label):
        if key == "13_thenar":
            w[i, 13], w[i, 0] = 0.6, 0.4
            continue
        if key in digit_of:
            d = digit_of[key]
        else:  # palm: near a knuckle it still shares weight with that finger
            d = min(DIGITS, key=lambda dg: np.linalg.norm(verts[i] - chains[dg.name][0]))
            if np.linalg.norm(verts[i] - chains[d.name][0]) > 0.02:
                w[i, 0] = 1.0
                continue
        pts = chains[d.name]
        s = np.zeros(3)
        for k in range(3):
            bone = pts[k + 1] - pts[k]
            s[k] = (verts[i] - pts[k]) @ (bone / np.linalg.norm(bone))
        past = _smoothstep(s, blend)  # past[k]: how far beyond joint k
        past = np.minimum.accumulate(past)  # a vertex is beyond joint k+1 only if beyond k
        w[i, 0] = 1.0 - past[0]
        w[i, d.joints[0]] = past[0] - past[1]
        w[i, d.joints[1]] = past[1] - past[2]
        w[i, d.joints[2]] = past[2]
    adjacency = trimesh.Trimesh(verts, faces, process=False).vertex_neighbors
    for _ in range(3):
        w = 0.5 * w + 0.5 * np.array([w[n].mean(0) for n in adjacency])
    return w / w.sum(1, keepdims=True)


def joint_regressor(verts: np.ndarray, joints: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """(16, 778) non-negative rows summing to 1 with ``J_regressor @ verts == joints``.

    Each joint uses the vertices skinned to it or its parent within a few cm, weighted toward
    the closest ones; non-negative least squares makes the reproduction exact.
    """
    reg = np.zeros((16, len(verts)))
    for j in range(16):
        dist = np.linalg.norm(verts - joints[j], axis=1)
        related = weights[:, j] + (weights[:, MANO_PARENTS[j]] if j else 0.0) > 0.05
        for count in (24, 48, 96, 192):
            cutoff = np.sort(dist[related])[min(count, related.sum()) - 1]
            cand = np.where(related & (dist <= cutoff))[0]
            if _inside_hull(verts[cand], joints[j]):
                break
        prior = np.exp(-((dist[cand] / dist[cand].mean()) ** 2))
        prior /= prior.sum()
        lam = 1e4
        a = np.vstack([lam * verts[cand].T, lam * np.ones(len(cand)), np.eye(len(cand))])
        b = np.concatenate([lam * joints[j], [lam], prior])
        x, _ = scipy.optimize.nnls(a, b, maxiter=5000)
        x /= x.sum()
        reg[j, cand] = x
        err = np.linalg.norm(reg[j] @ verts - joints[j])
        if err > 1e-4:
            raise RuntimeError(f"joint {j} regresses {err * 1e3:.2f} mm off")
    return reg


def _inside_hull(points: np.ndarray, p: np.ndarray) -> bool:
    """Whether p is a convex combination of the points (a feasibility LP)."""
    a_eq = np.vstack([points.T, np.ones(len(points))])
    res = scipy.optimize.linprog(
        np.zeros(len(points)), A_eq=a_eq, b_eq=np.append(p, 1.0), bounds=(0, None), method="highs"
    )
    return res.status == 0


SHAPE_NAMES = (
    "overall_size",
    "palm_width",
    "finger_length",
    "hand_thickness",
    "palm_length",
    "thumb_length",
    "finger_thickness",
    "index_vs_ring_length",
    "pinky_length",
    "finger_splay",
)


def shape_directions(
    verts: np.ndarray, weights: np.ndarray, joints: np.ndarray, chains: dict[str, np.ndarray]
) -> np.ndarray:
    """(778, 3, 10) displacement per unit beta, blended per bone by the skinning weights.

    One unit is roughly one standard deviation of adult variation (3-8 % of the dimension).
    """
    n = len(verts)
    out = np.zeros((n, 3, 10))
    digit_of = {j: d for d in DIGITS for j in d.joints}
    ex, ey, ez = np.eye(3)
    mid_z = chains["middle"][0][2]

    def per_bone(fn) -> np.ndarray:
        disp = np.zeros((n, 3))
        for j in range(16):
            disp += weights[:, j : j + 1] * fn(j)
        return disp

    def along(j: int, scale: float, names: tuple[str, ...]) -> np.ndarray:
        d = digit_of.get(j)
        if d is None or d.name not in names:
            return np.zeros((n, 3))
        base = chains[d.name][0]
        axis = chains[d.name][3] - base
        axis /= np.linalg.norm(axis)
        return scale * ((verts - base) @ axis)[:, None] * axis

    out[:, :, 0] = 0.05 * (verts - WRIST)
    out[:, :, 1] = per_bone(
        lambda j: (
            0.06
            * np.outer((verts[:, 2] if j == 0 else np.full(n, chains[digit_of[j].name][0][2])) - mid_z, ez)
        )
    )
    fingers = ("index", "middle", "ring", "pinky")
    out[:, :, 2] = per_bone(lambda j: along(j, 0.05, fingers))
    out[:, :, 3] = 0.07 * np.outer(verts[:, 1] - 0.002, ey)
    out[:, :, 4] = per_bone(
        lambda j: (
            0.05
            * np.outer((verts[:, 0] if j == 0 else np.full(n, chains[digit_of[j].name][0][0])) - WRIST[0], ex)
        )
    )
    thumb_base = chains["thumb"][0]
    out[:, :, 5] = per_bone(lambda j: 0.07 * (verts - thumb_base) if j in (13, 14, 15) else np.zeros((n, 3)))

    def radial(j: int) -> np.ndarray:
        if j == 0:
            return np.zeros((n, 3))
        a = joints[j]
        b = joints[j + 1] if j + 1 not in (4, 7, 10, 13, 16) else chains[digit_of[j].name][3]
        axis = (b - a) / np.linalg.norm(b - a)
        rel = verts - a
        return 0.06 * (rel - (rel @ axis)[:, None] * axis)

    out[:, :, 6] = per_bone(radial)
    out[:, :, 7] = per_bone(lambda j: along(j, 0.04, ("index",)) - along(j, 0.04, ("ring",)))
    out[:, :, 8] = per_bone(lambda j: along(j, 0.06, ("pinky",)))
    splay = {"index": 1.0, "middle": 0.0, "ring": -1.0, "pinky": -2.0}

    def spread(j: int) -> np.ndarray:
        d = digit_of.get(j)
        if d is None or d.name not in splay:
            return np.zeros((n, 3))
        angle = np.deg2rad(3.0) * splay[d.name]
        return angle * np.cross(ey, verts - chains[d.name][0])  # small rotation about +y

    out[:, :, 9] = per_bone(spread)
    return out


# --- finger pose PCA -----------------------------------------------------------------------------


def pose_pca(joints: np.ndarray, side: str, samples: int = 4000) -> tuple[np.ndarray, np.ndarray]:
    """PCA (components as rows, mean) of synthetic grasp-like finger poses within the limits."""
    rng = np.random.default_rng(SEED)
    frames = torch.as_tensor(anatomy_frames(joints, side))
    lim = np.deg2rad(np.array([LIMITS_DEG[j] for j in range(1, 16)]))  # (15, 3, 2)
    closure = rng.uniform(0.0, 1.0, size=(samples, 1))
    per_finger = rng.uniform(-0.25, 0.25, size=(samples, 15))
    lo, hi = lim[None, :, :, 0], lim[None, :, :, 1]
    bend = np.clip(closure + per_finger, 0.0, 1.0) * hi[:, :, 2]
    u = rng.uniform(0.0, 1.0, size=(samples, 15, 2))
    twist_spread = lo[:, :, :2] + u * (hi[:, :, :2] - lo[:, :, :2])
    euler = np.concatenate([twist_spread, bend[..., None]], -1)
    if side == "left":
        euler = euler * np.array([-1.0, -1.0, 1.0])
    local = frames @ matrix_from_euler_xyz(torch.as_tensor(euler)) @ frames.transpose(-1, -2)
    aa = matrix_to_axis_angle(local).reshape(samples, 45).numpy()
    mean = aa.mean(0)
    _, _, vt = np.linalg.svd(aa - mean, full_matrices=False)
    vt *= np.sign(vt[np.arange(45), np.abs(vt).argmax(1)])[:, None]
    return vt, mean


# --- assembly ----------------------------------------------------------------------------------------


def right_hand() -> dict:
    joints, _, chains = skeleton()
    mesh = build_mesh(chains)
    verts, faces = order_vertices(mesh, chains)
    weights = skinning_weights(verts, faces, joints, chains)
    reg = joint_regressor(verts, joints, weights)
    shapedirs = shape_directions(verts, weights, joints, chains)
    comps, mean = pose_pca(joints, "right")
    return {
        "v_template": verts,
        "f": faces.astype(np.uint32),
        "weights": weights,
        "J_regressor": scipy.sparse.csc_matrix(reg),
        "J": reg @ verts,
        "kintree_table": np.array([[2**32 - 1, *MANO_PARENTS[1:]], list(range(16))], np.int64),
        "shapedirs": shapedirs,
        "posedirs": np.zeros((N_VERTS, 3, 135)),
        "hands_components": comps,
        "hands_mean": mean,
        "hands_coeffs": np.zeros((0, 45)),
        "bs_type": "lrotmin",
        "bs_style": "lbs",
        "shape_names": list(SHAPE_NAMES),
        "surrogate": "aria2mano open surrogate hand v1 (generated, not derived from MANO data)",
    }


def mirror(right: dict) -> dict:
    """The left hand: reflect x, reverse the winding, map axis-angles (ax, ay, az) -> (ax, -ay, -az)."""
    flip = np.array([-1.0, 1.0, 1.0])
    aa_flip = np.tile([1.0, -1.0, -1.0], 15)
    left = dict(right)
    left["v_template"] = right["v_template"] * flip
    left["J"] = right["J"] * flip
    left["f"] = right["f"][:, ::-1].copy()
    left["shapedirs"] = right["shapedirs"] * flip[None, :, None]
    left["hands_components"] = right["hands_components"] * aa_flip
    left["hands_mean"] = right["hands_mean"] * aa_flip
    return left


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description="Generate the open surrogate MANO hand pickles.")
    parser.add_argument("--out", type=Path, default=OUT_DIR, help=f"output folder (default {OUT_DIR})")
    out_dir = parser.parse_args(argv).out
    right = right_hand()
    out_dir.mkdir(parents=True, exist_ok=True)
    for side, data in (("RIGHT", right), ("LEFT", mirror(right))):
        path = out_dir / f"SURROGATE_MANO_{side}.pkl"
        path.write_bytes(pickle.dumps(data, protocol=4))
        v = data["v_template"]
        print(
            f"{path.name}: {len(v)} vertices, {len(data['f'])} faces, "
            f"wrist->middle tip {np.linalg.norm(v[443] - data['J'][0]) * 100:.1f} cm"
        )


if __name__ == "__main__":
    main()
