"""The moves of a grasp that ``execution/search.py`` tries: rigid transforms of the whole grasp
(grasp and pre-grasp poses alike, so the approach keeps its direction relative to the hand)
about the grasp's centre c (the mean of the robot's fingertips at the grasp pose), in the frame
of the approach (a: the unit vector from the grasp to the pre-grasp position; u, v: two unit
vectors perpendicular to it, u along the palm frame's x projected off a):

    Δ = Trans(c + along · a) · Rot(a, spin) · Rot(u, tilt_u) · Rot(v, tilt_v) · Trans(−c)

so ``along`` < 0 moves the hand further into the grasp, ``spin`` turns it about its approach,
and the tilts change the approach's direction around c.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Move:
    along_m: float = 0.0  # along the approach: < 0 further into the grasp
    spin_deg: float = 0.0  # about the approach
    tilt_u_deg: float = 0.0  # about u (the palm's x, perpendicular to the approach)
    tilt_v_deg: float = 0.0  # about v = a × u


# In the order tried: the grasp as retargeted, then one kind of move at a time, then pairs. Chosen
# on the val split's oracle grasps, in rounds, each round's moves aimed at the grasps the earlier
# ones left dropped (docs/results_log.md, "The robot hand's own oracle"); the test split confirms.
MOVES = (
    Move(),
    *(Move(along_m=d) for d in (-0.01, 0.01, -0.02, 0.02, 0.03)),
    *(Move(spin_deg=a) for a in (15.0, -15.0, 30.0, -30.0, 45.0, -45.0)),
    *(Move(tilt_u_deg=a) for a in (15.0, -15.0, 30.0, -30.0, 45.0, -45.0, -60.0, -75.0, -90.0)),
    *(Move(tilt_v_deg=a) for a in (15.0, -15.0, 30.0, -30.0, 45.0, 60.0)),
    *(Move(along_m=-0.01, spin_deg=a) for a in (15.0, -15.0)),
    *(
        Move(along_m=d, tilt_u_deg=a)
        for d, a in ((0.01, -15.0), (0.01, -30.0), (0.02, -30.0), (-0.01, -15.0), (-0.01, -30.0))
    ),
    *(Move(along_m=d, tilt_u_deg=a) for a in (-45.0, -60.0) for d in (0.01, -0.01)),
    *(Move(spin_deg=s, tilt_u_deg=a) for a in (-30.0, -45.0) for s in (15.0, -15.0)),
    *(Move(tilt_u_deg=a, tilt_v_deg=b) for a, b in ((-30.0, 30.0), (-45.0, 30.0), (-30.0, 45.0))),
    *(Move(tilt_u_deg=a, tilt_v_deg=30.0) for a in (-15.0, -60.0)),
    *(Move(spin_deg=s, tilt_v_deg=45.0) for s in (15.0, -15.0)),
    Move(along_m=0.01, tilt_v_deg=30.0),
)


def move_transform(move: Move, centre: np.ndarray, approach: np.ndarray, palm_x: np.ndarray) -> np.ndarray:
    """Δ of the module docstring (4 x 4, the grasps' frame)."""
    from scipy.spatial.transform import Rotation  # here: the CLI imports MOVES at start-up

    a = approach / np.linalg.norm(approach)
    u = palm_x - (palm_x @ a) * a
    if np.linalg.norm(u) < 1e-6:  # the palm's x along the approach: any perpendicular will do
        u = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(a, u)
    R = (
        Rotation.from_rotvec(np.deg2rad(move.spin_deg) * a)
        * Rotation.from_rotvec(np.deg2rad(move.tilt_u_deg) * u)
        * Rotation.from_rotvec(np.deg2rad(move.tilt_v_deg) * v)
    ).as_matrix()
    D = np.eye(4)
    D[:3, :3] = R
    D[:3, 3] = centre + move.along_m * a - R @ centre
    return D
