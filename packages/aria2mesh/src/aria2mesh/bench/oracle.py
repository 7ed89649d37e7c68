"""Oracle grasps: a synthesiser of human-like grasps, kept only when they pass the protocol.

Candidates are palm placements around the object -- from above (palm down) and from the side
(palm facing the object's axis, thumb up), over azimuths the camera side favours -- with power
wraps for larger objects and precision grasps (thumb, index, middle) for small ones. Each finger
closes along a fixed flexion curve until it touches the object (a sampled SDF of the watertight
mesh); the thumb opposes. Every candidate then runs through the real protocol in simulation and
only successes are kept, chosen to spread over positions and orientations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from aria2mesh.bench.handpose import (
    closure_euler,
    finger_points,
    local_from_euler,
    palm_thickness,
    wrist_from_palm,
)
from aria2mesh.bench.protocol import GraspSim
from aria2mesh.bench.sdf import MeshSDF
from aria2mesh.io.canonical_hand import CanonicalHand

DIGITS = ("thumb", "index", "middle", "ring", "pinky")
DIGIT_JOINTS = {
    "thumb": (13, 14, 15),
    "index": (1, 2, 3),
    "middle": (4, 5, 6),
    "ring": (10, 11, 12),
    "pinky": (7, 8, 9),
}


@dataclass(frozen=True)
class Candidate:
    wrist_rot: np.ndarray
    wrist_pos: np.ndarray
    fingers: np.ndarray  # (15, 3, 3)
    kind: str


def _palm_axes(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Right-handed palm axes (columns x, y, z = x cross y) from the palm normal and thumb direction."""
    x = x / np.linalg.norm(x)
    y = y - (y @ x) * x
    y = y / np.linalg.norm(y)
    return np.stack([x, y, np.cross(x, y)], axis=1)


def close_fingers(
    hand: CanonicalHand,
    sdf: MeshSDF,
    wrist_rot: np.ndarray,
    wrist_pos: np.ndarray,
    active: tuple[str, ...],
    *,
    steps: int = 16,
    squeeze: float = 0.02,
) -> tuple[np.ndarray, bool]:
    """Local finger rotations (15, 3, 3) closing each active digit link by link until it touches.

    Joints bend one after the other, proximal to distal (as a finger wraps): each sweeps its flexion
    range until the skin of the links it moves touches the object (a sampled SDF), and stops at the
    surface (bisected; ``squeeze`` adds a fraction of the range past it). The protocol's extra
    flexion then provides the grip. Inactive digits curl loosely out of
    the way. Also returns whether the palm starts clear of the object.
    """
    owner = hand["lbs_weights"].argmax(1)
    euler = closure_euler(np.where([d in active for d in DIGITS], 0.0, 0.55))
    full = closure_euler(np.ones(5)) - closure_euler(np.zeros(5))  # range of every joint's sweep
    levels = np.linspace(0.0, 1.0, steps)
    palm = finger_points(hand, wrist_rot[None], wrist_pos[None], local_from_euler(hand, euler)[None])["palm"]
    clear = bool(sdf(palm[0]).min() > 0.0)
    wr, wp = wrist_rot[None], wrist_pos[None]

    def deepest(trial: np.ndarray, moved: np.ndarray) -> np.ndarray:
        n = len(trial)
        verts = finger_points(hand, np.repeat(wr, n, 0), np.repeat(wp, n, 0), local_from_euler(hand, trial))
        return sdf(verts["_vertices"][:, moved]).min(1)

    for digit in active:
        joints = DIGIT_JOINTS[digit]
        for k, joint in enumerate(joints):
            moved = np.isin(owner, joints[k:])  # this link and the ones beyond it
            trial = np.repeat(euler[None], steps, 0)
            trial[:, joint - 1] += levels[:, None] * full[joint - 1]
            touching = np.nonzero(deepest(trial, moved) <= 0.0)[0]
            if not len(touching):
                euler[joint - 1] += full[joint - 1]
                continue
            # Bisect between the last clear level and the first touching one: stop at the surface.
            lo, hi = (levels[touching[0] - 1] if touching[0] else 0.0), levels[touching[0]]
            for _ in range(4):
                mid = 0.5 * (lo + hi)
                probe = euler.copy()
                probe[joint - 1] += mid * full[joint - 1]
                lo, hi = (mid, hi) if deepest(probe[None], moved)[0] > 0.0 else (lo, mid)
            euler[joint - 1] += min(1.0, hi + squeeze) * full[joint - 1]
    return local_from_euler(hand, euler), clear


def candidates(
    hand: CanonicalHand,
    mesh: trimesh.Trimesh,
    sdf: MeshSDF,
    rng: np.random.Generator,
    *,
    azimuths: int = 8,
    random: int = 24,
) -> list[Candidate]:
    """Palm placements around an object at rest (world frame: z up, table at z = 0).

    Top grasps put the palm skin just above the object's top, palm down, with the object under the
    finger bases; side grasps put it against the object's side, thumb up, fingers wrapping
    horizontally, at two heights the hand can reach without touching the table.
    """
    lo, hi = mesh.bounds
    centre = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, 0.0])
    height = hi[2]
    hull = mesh.convex_hull.vertices
    small = mesh.extents.max() <= 0.10
    skin = palm_thickness(hand) + 0.003
    up = np.array([0.0, 0.0, 1.0])
    out: list[Candidate] = []

    def add(axes: np.ndarray, palm_centre: np.ndarray, active: tuple[str, ...], kind: str) -> None:
        rot, pos = wrist_from_palm(hand, axes, palm_centre)
        fingers, clear = close_fingers(hand, sdf, rot, pos, active)
        if clear:
            out.append(Candidate(rot, pos, fingers, kind))

    for k in range(azimuths):
        az = 2 * np.pi * (k + rng.uniform(-0.2, 0.2)) / azimuths
        radial = np.array([np.cos(az), np.sin(az), 0.0])
        axes = _palm_axes(-up, np.cross(up, radial))  # palm down, fingers along +radial
        for back in (0.02, 0.035):
            top = centre + up * (height + skin) - back * radial
            add(axes, top, DIGITS, "power_top")
            if small:
                add(axes, top, ("thumb", "index", "middle"), "precision_top")
        if height >= 0.05:
            reach = float(((hull - centre) @ radial).max())
            tangent = np.cross(up, radial)
            # Palm toward the axis; the thumb up (roll 0) or tilted toward the tangent, so that
            # it opposes the fingers around the object instead of resting on top.
            for roll in (0.0, np.pi / 4, np.pi / 2.5):
                thumb = np.cos(roll) * up + np.sin(roll) * tangent
                axes = _palm_axes(-radial, thumb)
                for frac in (0.35, 0.6):
                    z = float(np.clip(frac * height, 0.05, max(0.05, height - 0.015)))
                    side = centre + radial * (reach + skin) + up * z - 0.015 * axes[:, 2]
                    add(axes, side, DIGITS, "power_side")
    # Free approaches: palm facing the object from random directions of the upper hemisphere
    # (the side a camera sees), random roll about the palm normal.
    c = mesh.center_mass
    for _ in range(random):
        el, az, roll = (
            rng.uniform(np.deg2rad(15), np.deg2rad(90)),
            rng.uniform(0, 2 * np.pi),
            rng.uniform(-np.pi, np.pi),
        )
        u = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        ts = np.linspace(0.0, 0.3, 301)
        outside = np.nonzero(sdf(c[None] + ts[:, None] * u) > 0)[0]
        if not len(outside):
            continue
        ref = np.cross(u, up) if abs(u[2]) < 0.95 else np.cross(u, [1.0, 0, 0])
        ref /= np.linalg.norm(ref)
        thumb = np.cos(roll) * ref + np.sin(roll) * np.cross(u, ref)
        axes = _palm_axes(-u, thumb)
        palm_centre = c + u * (ts[outside[0]] + skin) - 0.015 * axes[:, 2]
        add(
            axes,
            palm_centre,
            DIGITS if not small or rng.uniform() < 0.5 else ("thumb", "index", "middle"),
            "power_free",
        )
    return out


def jittered(
    hand: CanonicalHand,
    sdf: MeshSDF,
    c: Candidate,
    rng: np.random.Generator,
    *,
    shift_m: float = 0.006,
    turn_rad: float = 0.12,
) -> Candidate | None:
    """A nearby placement of the same palm: wrist moved and turned a little, fingers re-closed."""
    from scipy.spatial.transform import Rotation

    turn = Rotation.from_rotvec(rng.normal(scale=turn_rad / np.sqrt(3), size=3)).as_matrix()
    palm_origin = c.wrist_rot @ (hand["palm_origin"] - hand["rest_joints"][0]) + c.wrist_pos
    axes = turn @ c.wrist_rot @ hand["palm_axes"]
    rot, pos = wrist_from_palm(hand, axes, palm_origin + rng.normal(scale=shift_m / np.sqrt(3), size=3))
    active = DIGITS if c.kind != "precision_top" else ("thumb", "index", "middle")
    fingers, clear = close_fingers(hand, sdf, rot, pos, active)
    return Candidate(rot, pos, fingers, c.kind) if clear else None


def pregrasp_is_clear(
    sim: GraspSim,
    hand: CanonicalHand,
    sdf: MeshSDF,
    c: Candidate,
    clearance: float = 0.003,
) -> bool:
    """The open hand at the protocol's pre-grasp touches neither the table nor the object."""
    axes = c.wrist_rot @ hand["palm_axes"]
    pre = c.wrist_pos - sim.params.pregrasp_offset_m * (axes[:, 0] + axes[:, 2])
    flat = np.broadcast_to(np.eye(3), (1, 15, 3, 3))
    verts = finger_points(hand, c.wrist_rot[None], pre[None], flat)["_vertices"][0]
    return bool(verts[:, 2].min() > clearance and sdf(verts).min() > clearance)


def spread(poses: np.ndarray, count: int) -> list[int]:
    """Farthest-point choice of ``count`` rows (features: position and rotation)."""
    if len(poses) <= count:
        return list(range(len(poses)))
    chosen = [0]
    dist = np.linalg.norm(poses - poses[0], axis=1)
    while len(chosen) < count:
        nxt = int(np.argmax(dist))
        chosen.append(nxt)
        dist = np.minimum(dist, np.linalg.norm(poses - poses[nxt], axis=1))
    return chosen


def synthesise(
    sim: GraspSim,
    hand: CanonicalHand,
    mesh_world: trimesh.Trimesh,
    *,
    count: int = 10,
    seed: int = 0,
    threads: int = 1,
) -> tuple[list[Candidate], dict]:
    """Up to ``count`` physics-verified grasps for the object in ``sim`` (world frame), and stats."""
    rng = np.random.default_rng(seed)
    sdf = MeshSDF(mesh_world)
    cands = [c for c in candidates(hand, mesh_world, sdf, rng) if pregrasp_is_clear(sim, hand, sdf, c)]
    if not cands:
        return [], {"candidates": 0, "passed": 0}
    outcomes = sim.run(
        np.array([c.wrist_pos for c in cands]),
        np.array([c.wrist_rot for c in cands]),
        np.array([c.fingers for c in cands]),
        hand["palm_axes"],
        threads,
    )
    passed = [c for c, o in zip(cands, outcomes, strict=True) if o.success]
    # Too few? Jitter the successful placements (a few mm, a few degrees), re-close the fingers
    # and keep the variants that pass too.
    for _ in range(3):
        if not passed or len(passed) >= count:
            break
        variants = [
            v for v in (jittered(hand, sdf, c, rng) for c in passed for _ in range(3)) if v is not None
        ]
        variants = [v for v in variants if pregrasp_is_clear(sim, hand, sdf, v)]
        if not variants:
            break
        more = sim.run(
            np.array([c.wrist_pos for c in variants]),
            np.array([c.wrist_rot for c in variants]),
            np.array([c.fingers for c in variants]),
            hand["palm_axes"],
            threads,
        )
        outcomes += more
        passed += [c for c, o in zip(variants, more, strict=True) if o.success]
    chosen = []
    if passed:
        feats = np.array([np.concatenate([c.wrist_pos * 10, c.wrist_rot.ravel()]) for c in passed])
        chosen = [passed[i] for i in spread(feats, count)]
    stages: dict[str, int] = {}
    for o in outcomes:
        stages[o.stage] = stages.get(o.stage, 0) + 1
    return chosen, {"candidates": len(cands), "passed": len(passed), "stages": stages}
