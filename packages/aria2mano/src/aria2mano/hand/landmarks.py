"""Joint and landmark orders of MANO, OpenPose and Aria, and the maps between them.

Three orders are used (docs/conventions.md):

- ``MANO16_TIPS``: the 16 MANO joints followed by the five fingertip vertices
  (thumb, index, middle, ring, pinky) -- 21 rows.
- ``OPENPOSE21``: the on-disk landmark order: wrist, then thumb, index, middle, ring, pinky,
  each from the base joint to the tip.
- ``ARIA21``: Aria MPS hand-tracking landmarks (five tips, wrist, thumb, fingers, palm centre).
"""

from __future__ import annotations

MANO_JOINT_NAMES: tuple[str, ...] = (
    "wrist",
    "index1",
    "index2",
    "index3",
    "middle1",
    "middle2",
    "middle3",
    "pinky1",
    "pinky2",
    "pinky3",
    "ring1",
    "ring2",
    "ring3",
    "thumb1",
    "thumb2",
    "thumb3",
)

MANO_PARENTS: tuple[int, ...] = (-1, 0, 1, 2, 0, 4, 5, 0, 7, 8, 0, 10, 11, 0, 13, 14)

# smplx / HOT3D fingertip vertex ids, thumb, index, middle, ring, pinky.
TIP_VERTEX_IDS: tuple[int, ...] = (744, 320, 443, 554, 671)
TIP_NAMES: tuple[str, ...] = ("thumb_tip", "index_tip", "middle_tip", "ring_tip", "pinky_tip")

MANO16_TIPS_NAMES: tuple[str, ...] = MANO_JOINT_NAMES + TIP_NAMES

OPENPOSE21_NAMES: tuple[str, ...] = (
    "wrist",
    "thumb_cmc",
    "thumb_mcp",
    "thumb_ip",
    "thumb_tip",
    "index_mcp",
    "index_pip",
    "index_dip",
    "index_tip",
    "middle_mcp",
    "middle_pip",
    "middle_dip",
    "middle_tip",
    "ring_mcp",
    "ring_pip",
    "ring_dip",
    "ring_tip",
    "pinky_mcp",
    "pinky_pip",
    "pinky_dip",
    "pinky_tip",
)

# OPENPOSE21[i] = MANO16_TIPS[OPENPOSE_FROM_MANO16_TIPS[i]]
OPENPOSE_FROM_MANO16_TIPS: tuple[int, ...] = (
    0,
    13,
    14,
    15,
    16,
    1,
    2,
    3,
    17,
    4,
    5,
    6,
    18,
    10,
    11,
    12,
    19,
    7,
    8,
    9,
    20,
)

ARIA21_NAMES: tuple[str, ...] = (
    "thumb_tip",
    "index_tip",
    "middle_tip",
    "ring_tip",
    "pinky_tip",
    "wrist",
    "thumb_intermediate",
    "thumb_distal",
    "index_proximal",
    "index_intermediate",
    "index_distal",
    "middle_proximal",
    "middle_intermediate",
    "middle_distal",
    "ring_proximal",
    "ring_intermediate",
    "ring_distal",
    "pinky_proximal",
    "pinky_intermediate",
    "pinky_distal",
    "palm_center",
)

# For Aria landmark a < 20: MANO16_TIPS row MANO16_TIPS_FROM_ARIA[a] (HOT3D's mapping).
MANO16_TIPS_FROM_ARIA: tuple[int, ...] = (
    16,
    17,
    18,
    19,
    20,
    0,
    14,
    15,
    1,
    2,
    3,
    4,
    5,
    6,
    10,
    11,
    12,
    7,
    8,
    9,
)

# For Aria landmark a < 20: OPENPOSE21 row OPENPOSE_FROM_ARIA[a]. Aria 20 (palm centre) has
# no partner; OpenPose 1 (thumb CMC) is never observed by Aria.
OPENPOSE_FROM_ARIA: tuple[int, ...] = tuple(OPENPOSE_FROM_MANO16_TIPS.index(m) for m in MANO16_TIPS_FROM_ARIA)

FINGERS: tuple[str, ...] = ("thumb", "index", "middle", "ring", "pinky")
# MANO joint ids of each finger, proximal to distal.
FINGER_JOINTS: dict[str, tuple[int, int, int]] = {
    "thumb": (13, 14, 15),
    "index": (1, 2, 3),
    "middle": (4, 5, 6),
    "ring": (10, 11, 12),
    "pinky": (7, 8, 9),
}
