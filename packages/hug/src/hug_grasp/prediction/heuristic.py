"""The geometric baseline: the grasp a roboticist writes in an afternoon, on the model's own inputs.

From the clicked point q and the observed points around it (the model's 0.3 m crop, camera frame):

1. **Object points.** The crop's points raised off the support surface near q
   (``perception/support.py``); a click on the support itself is refused.
2. **Approach.** The palm faces the object along the view ray a (camera -> q): the palm frame's x
   axis (out of the palmar surface, docs/formats.md §2) is a, and the palm centre sits
   ``standoff_m`` in front of the object's nearest observed point along the ray.
3. **Grasp type by size.** The object's extent across the ray, along its principal axes: wider
   than ``power_min_width_m`` on its narrow side gets a power grasp (all five fingers wrap),
   narrower a precision grasp (thumb, index and middle close on it; ring and little curl away).
   The fingers point across the narrow side (palm z axis), the thumb along the long side.
4. **Fingers closed to contact.** Each finger bends (MCP, PIP, DIP together, in the anatomical
   bend axes of the canonical hand, conventions.md §9) from flat until one of its joints or its
   tip comes within ``contact_m`` of an observed object point, or to its full bend.
5. **K grasps.** The finger direction turns about a over ± ``roll_deg`` (and both ways round), so
   the K grasps differ in how the hand is rolled about the view ray.

Its interface is the model predictor's (``sample_params``, ``sample_grasps``; ``prediction/frame.py``),
so ``hug predict`` and ``hug bench`` run it on the same views, clicks and protocol
(``--method heuristic``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import cast

import numpy as np
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

from hug_grasp.data.samples import SampleParams
from hug_grasp.hand.posing import HandPosing
from hug_grasp.io.canonical_hand import CanonicalHand
from hug_grasp.perception.support import SupportParams, points_to_grasp

FINGERS = {
    "index": (1, 2, 3),
    "middle": (4, 5, 6),
    "little": (7, 8, 9),
    "ring": (10, 11, 12),
    "thumb": (13, 14, 15),
}
# OpenPose landmark rows of each finger's joints and tip (the contact test uses all four).
LANDMARKS = {
    "thumb": (2, 3, 4),
    "index": (6, 7, 8),
    "middle": (10, 11, 12),
    "ring": (14, 15, 16),
    "little": (18, 19, 20),
}
# Full bend (radians) of each finger's three joints; the thumb's CMC bends less.
FULL_BEND = {"thumb": (0.5, 0.9, 0.9), **{f: (1.4, 1.5, 1.1) for f in ("index", "middle", "ring", "little")}}
PRECISION = ("thumb", "index", "middle")


@dataclass(frozen=True)
class HeuristicParams:
    support: SupportParams = field(default_factory=SupportParams)
    standoff_m: float = 0.015
    power_min_width_m: float = 0.06
    contact_m: float = 0.006
    roll_deg: float = 45.0
    closing_steps: int = 24


class HeuristicPredictor:
    """Geometric grasps of the canonical hand ``hand`` for a clicked object (module docstring)."""

    def __init__(self, hand: CanonicalHand, params: HeuristicParams | None = None) -> None:
        self.hand, self.params = hand, params or HeuristicParams()
        self.posing = HandPosing(hand)
        self.hand_checksum, self.side = hand.checksum, hand.side
        frames = np.asarray(hand["anatomy_frames"], np.float64)  # (15, 3, 3), columns b, u, l
        self.bend_axes = frames[:, :, 2] / np.linalg.norm(frames[:, :, 2], axis=1, keepdims=True)

    @property
    def sample_params(self) -> SampleParams:
        return SampleParams(random_query=False)

    def sample_grasps(
        self, inputs: dict[str, np.ndarray], samples: int, steps: int = 50, seed: int = 0
    ) -> dict[str, np.ndarray]:
        p = self.params
        query = inputs["query"].astype(np.float64)
        points = inputs["points"].astype(np.float64)
        # A click on the support never gets here with predict_frame's support check on.
        obj = points_to_grasp(query, points, seed, self.params.support)
        a = query / np.linalg.norm(query)  # the view ray: the palm's outward normal
        across = obj - np.outer(obj @ a, a)
        centred = across - across.mean(0)
        narrow_axis = np.linalg.svd(centred, full_matrices=False)[2][1]  # the long axis is row 0
        narrow_width = float(np.ptp(centred @ narrow_axis))
        power = narrow_width > p.power_min_width_m
        front = obj[np.argmin(obj @ a)]
        centre = query + a * (front @ a - query @ a - p.standoff_m)
        rolls = np.deg2rad(np.linspace(-p.roll_deg, p.roll_deg, samples) if samples > 1 else np.zeros(1))
        flips = np.where(np.arange(samples) % 2 == 0, 1.0, -1.0)
        palm_axes = np.asarray(self.hand["palm_axes"], np.float64)
        offset = np.asarray(self.hand["palm_origin"]) - np.asarray(self.hand["rest_joints"])[0]
        rotations, wrists = [], []
        for roll, flip in zip(rolls, flips, strict=True):
            z = Rotation.from_rotvec(a * roll).as_matrix() @ (flip * narrow_axis)  # across the narrow side
            z -= a * (z @ a)
            z /= np.linalg.norm(z)
            target = np.stack([a, np.cross(z, a), z], axis=1)  # palm x, y = z × x, z as columns
            R = target @ palm_axes.T  # MANO frame -> camera, with R @ palm_axes = target
            rotations.append(R)
            wrists.append(centre - R @ offset)
        R = np.stack(rotations)
        wrist = np.stack(wrists)
        bends = self._close_to_contact(wrist, R, obj, power)
        fingers = self._finger_rotations(bends)
        return {
            "wrist_position": wrist,
            "wrist_rotation": R,
            "finger_rotations": fingers,
            "landmarks": self.posing(wrist, R, fingers),
        }

    def _finger_rotations(self, bends: np.ndarray) -> np.ndarray:
        """(K, 15) bend angles -> (K, 15, 3, 3) local rotations about the anatomical bend axes."""
        rotvecs = bends[:, :, None] * self.bend_axes[None]  # (K, 15, 3)
        return Rotation.from_rotvec(rotvecs.reshape(-1, 3)).as_matrix().reshape(len(bends), 15, 3, 3)

    def _close_to_contact(self, wrist: np.ndarray, R: np.ndarray, obj: np.ndarray, power: bool) -> np.ndarray:
        """(K, 15) bends: each finger's first closing step whose tip reaches the object."""
        p = self.params
        k, steps = len(wrist), p.closing_steps
        fractions = np.linspace(0.0, 1.0, steps + 1)
        full = np.zeros(15)
        for name, joints in FINGERS.items():
            full[[j - 1 for j in joints]] = FULL_BEND[name]
        trial = fractions[:, None] * full[None, :]  # (S, 15): all fingers at the same fraction
        bends = np.repeat(trial[None], k, 0).reshape(-1, 15)
        posed = self.posing(
            np.repeat(wrist, steps + 1, 0), np.repeat(R, steps + 1, 0), self._finger_rotations(bends)
        )
        lm = posed.reshape(k, steps + 1, 21, 3)
        tree = cKDTree(obj)
        out = np.zeros((k, 15))
        for name, joints in FINGERS.items():
            cols = [j - 1 for j in joints]
            if not power and name not in PRECISION:  # curled out of the way
                out[:, cols] = full[cols]
                continue
            rows = list(LANDMARKS[name])
            # (M, 3) points in: (M,) distances out (the stub also allows one point's float)
            dist, _ = cast("tuple[np.ndarray, np.ndarray]", tree.query(lm[:, :, rows].reshape(-1, 3)))
            touching = cast(np.ndarray, (dist.reshape(k, steps + 1, len(rows)) <= p.contact_m).any(-1))
            first = np.where(touching.any(1), touching.argmax(1), steps)
            out[:, cols] = fractions[first][:, None] * full[cols][None, :]
        return out
