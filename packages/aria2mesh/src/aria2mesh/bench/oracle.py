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


def close_fingers(hand: CanonicalHand, sdf: MeshSDF, wrist_rot: np.ndarray, wrist_pos: np.ndarray,
                  active: tuple[str, ...], steps: int = 24, squeeze: float = 0.04) -> tuple[np.ndarray, bool]:  # fmt: skip
    """Local finger rotations (15, 3, 3) with each active digit closed to first contact (+ squeeze).

    Inactive digits curl loosely out of the way. Returns also whether the palm starts clear.
    """
    closure = np.where([d in active for d in DIGITS], 0.0, 0.55)
    levels = np.linspace(0.0, 1.0, steps)
    trial = np.repeat(closure[None], steps, 0)
    for k, digit in enumerate(DIGITS):
        if digit in active:
            trial[:, k] = levels
    fingers = local_from_euler(hand, closure_euler(trial))
    pts = finger_points(hand, np.repeat(wrist_rot[None], steps, 0), np.repeat(wrist_pos[None], steps, 0), fingers)
    clear = bool(sdf(pts["palm"][0]).min() > 0.0)
    for k, digit in enumerate(DIGITS):
        if digit not in active:
            continue
        d = sdf(pts[digit]).min(1) - 0.008  # bones are ~8 mm in radius
        touching = np.nonzero(d <= 0)[0]
        closure[k] = min(1.0, levels[touching[0]] + squeeze) if len(touching) else 1.0
    return local_from_euler(hand, closure_euler(closure)), clear


def candidates(hand: CanonicalHand, mesh: trimesh.Trimesh, sdf: MeshSDF, rng: np.random.Generator,
               azimuths: int = 8) -> list[Candidate]:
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
            axes = _palm_axes(-radial, up)  # palm toward the axis, thumb up
            for frac in (0.35, 0.6):
                z = float(np.clip(frac * height, 0.05, max(0.05, height - 0.015)))
                side = centre + radial * (reach + skin) + up * z - 0.015 * axes[:, 2]
                add(axes, side, DIGITS, "power_side")
    return out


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


def synthesise(sim: GraspSim, hand: CanonicalHand, mesh_world: trimesh.Trimesh, count: int = 10, seed: int = 0,
               threads: int = 1) -> tuple[list[Candidate], dict]:  # fmt: skip
    """Up to ``count`` physics-verified grasps for the object in ``sim`` (world frame), and stats."""
    rng = np.random.default_rng(seed)
    sdf = MeshSDF(mesh_world)
    cands = candidates(hand, mesh_world, sdf, rng)
    if not cands:
        return [], {"candidates": 0, "passed": 0}
    outcomes = sim.run(np.array([c.wrist_pos for c in cands]), np.array([c.wrist_rot for c in cands]),
                       np.array([c.fingers for c in cands]), hand["palm_axes"], threads)  # fmt: skip
    passed = [c for c, o in zip(cands, outcomes, strict=True) if o.success]
    chosen = []
    if passed:
        feats = np.array([np.concatenate([c.wrist_pos * 10, c.wrist_rot.ravel()]) for c in passed])
        chosen = [passed[i] for i in spread(feats, count)]
    stages: dict[str, int] = {}
    for o in outcomes:
        stages[o.stage] = stages.get(o.stage, 0) + 1
    return chosen, {"candidates": len(cands), "passed": len(passed), "stages": stages}
