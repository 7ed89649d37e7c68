"""Kinematic tables of the shipped robot hands, from the vendors' published descriptions.

Each hand is a tree of joints (origin xyz in metres and rpy in radians in the parent link,
rotation axis in the child link, limits in radians). The root link ``palm`` is the robot hand
frame of conventions.md §7: x palmar, y toward the thumb, z toward the fingertips.

- **Ability** (PSYONIC, right): 6 actuated joints; each finger's second joint is coupled to
  the first by PSYONIC's linear fit of the four-bar linkage, q2 = 1.05851325·q1 + 0.72349796.
  Origins and limits as in the dex-urdf description (MIT), which dex-retargeting loads.
- **WUJI** (right): 20 joints, four per finger (MCP flexion, MCP abduction, PIP, DIP; the thumb's
  four), each about its local y axis. Origins and limits as in wuji-hand-description (MIT).
"""

from __future__ import annotations

from dataclasses import dataclass

ABILITY_COUPLING = (1.05851325, 0.72349796)  # q2 = multiplier * q1 + offset


@dataclass(frozen=True)
class Joint:
    name: str
    parent: str
    child: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    axis: tuple[float, float, float] | None = None  # None: a fixed joint
    lower: float = 0.0
    upper: float = 0.0
    effort: float = 1.0  # N m
    velocity: float = 8.0  # rad / s
    mimic: tuple[str, float, float] | None = None  # (source joint, multiplier, offset)


@dataclass(frozen=True)
class HandTable:
    name: str
    joints: tuple[Joint, ...]
    tips: dict[str, str]  # finger -> tip link
    radius: float  # phalanx collision radius, m


def _ability() -> HandTable:
    z = (0.0, 0.0, 1.0)
    mult, off = ABILITY_COUPLING
    joints = [
        Joint("palm_to_base", "palm", "hand_base", (0, 0, 0), (0, 0, -1.57079)),
        Joint(
            "base_to_fingers",
            "hand_base",
            "finger_base",
            (-24.0476665e-3, 3.78124745e-3, 32.32964923e-3),
            (3.14148426, -0.08848813, -3.14036612),
        ),
        Joint(
            "thumb_q1",
            "finger_base",
            "thumb_L1",
            (0, 0, 0),
            (3.141592653589793, 0, -0.18884434641020664),
            z,
            -2.0943951,
            0.0,
            1.2,
            40.338888721,
        ),
        Joint(
            "thumb_q2",
            "thumb_L1",
            "thumb_L2",
            (27.8283501e-3, 0, 14.7507e-3),
            (1.832595714594045, 0, 0),
            z,
            0.0,
            2.0943951,
            6.0,
            8.0677777442,
        ),
        Joint("thumb_tip_joint", "thumb_L2", "thumb_tip", (0.065, 0.016, 0)),
    ]
    mcp = {  # finger -> (origin in finger_base, rpy)
        "index": ((9.49e-3, -13.04e-3, -62.95e-3), (-1.1595426535897932, 1.284473, -1.0510016535897932)),
        "middle": (
            (-9.653191e-3, -15.310271e-3, -67.853949e-3),
            (-1.2810616535897934, 1.308458, -1.2453756535897933),
        ),
        "ring": (
            (-29.95426e-3, -14.212492e-3, -67.286105e-3),
            (-1.424994653589793, 1.321452, -1.4657306535897934),
        ),
        "pinky": (
            (-49.521293e-3, -11.004583e-3, -63.029065e-3),
            (-1.3764826535897934, 1.32222, -1.4832096535897932),
        ),
    }
    for finger, (xyz, rpy) in mcp.items():
        joints += [
            Joint(
                f"{finger}_q1", "finger_base", f"{finger}_L1", xyz, rpy, z, 0.0, 2.0943951, 6.0, 8.0677777442
            ),
            Joint(
                f"{finger}_q2",
                f"{finger}_L1",
                f"{finger}_L2",
                (38.472723e-3, 3.257695e-3, 0),
                (0, 0, 0.084474),
                z,
                0.0,
                2.6586,
                6.0,
                8.0677777442,
                mimic=(f"{finger}_q1", mult, off),
            ),
            Joint(f"{finger}_tip_joint", f"{finger}_L2", f"{finger}_tip", (0.035, -0.018, 0)),
        ]
    tips = {f: f"{f}_tip" for f in ("thumb", "index", "middle", "ring", "pinky")}
    return HandTable("ability", tuple(joints), tips, 0.008)


def _wuji() -> HandTable:
    y = (0.0, 1.0, 0.0)
    # Per finger: joint1 origin and rpy in the palm, then joints 2..4 and the tip in their parents.
    first = {
        1: ((0.0084399, 0.020587, 0.028893), (-1.328, -0.37161, -0.7307)),
        2: ((-0.0058701, 0.029434, 0.091917), (-0.11071, -0.071139, -0.21822)),
        3: ((-0.01046, 0.0074615, 0.089544), (-5.0886e-05, -0.087266, 0.00058387)),
        4: ((-0.0076649, -0.013712, 0.084429), (0.090375, -0.083436, 0.047127)),
        5: ((-0.002268651, -0.03400111, 0.07428134), (0.1924837, -0.09251723, 0.1576728)),
    }
    thumb_chain = [
        ((-0.0047549, -0.0058191, 0.014132), (0.57428, 0.23677, -1.3382)),
        ((-0.000266705, 0.0009915016, 0.03466562), (0.04904945, 0.01731124, 1.233052)),
        ((0, 0.0002, 0.0295), (0, 0, 0)),
    ]
    limits = {
        1: ((0.0475, 1.6033), (-0.1387, 0.9324), (-0.4642, 1.5623), (-0.4699, 1.5568)),
        2: ((-0.1585, 1.5604), (-0.37, 0.37), (-0.4777, 1.5485), (-0.4683, 1.5753)),
        3: ((-0.1644, 1.5516), (-0.37, 0.37), (-0.4739, 1.5512), (-0.4684, 1.5745)),
        4: ((-0.1554, 1.5585), (-0.37, 0.37), (-0.4765, 1.5487), (-0.4777, 1.5634)),
        5: ((-0.1626, 1.5585), (-0.37, 0.37), (-0.4768, 1.5490), (-0.4683, 1.5735)),
    }
    # Joint torque limits (N m), as the vendor's MJCF limits its actuators (forcerange).
    efforts = {
        1: (0.4452, 0.4259, 0.1888, 0.1468),
        2: (0.6188, 0.1822, 0.2251, 0.217),
        3: (0.6494, 0.1827, 0.2078, 0.2018),
        4: (0.6389, 0.1832, 0.2249, 0.2044),
        5: (0.6441, 0.1798, 0.2384, 0.1866),
    }
    tip_offset = {
        1: (-0.00105, -0.0002, 0.0313),
        2: (-0.00105, 0.0002, 0.0267),
        3: (-0.001049087, 0.0002010395, 0.0267),
        4: (-0.00105961, 0.0001904508, 0.0267),
        5: (-0.001044639, 0.0002113095, 0.0267),
    }
    finger_chain = [
        ((0.0022, 0, 0.004), (0, 0, 1.570796)),
        ((0, 0.00475, 0.04361769), (0, 0, -1.571065)),
        ((0, -0.0002, 0.0295), (0, 0, 0)),
    ]
    names = {1: "thumb", 2: "index", 3: "middle", 4: "ring", 5: "pinky"}
    joints = []
    for i in range(1, 6):
        chain = [first[i], *(thumb_chain if i == 1 else finger_chain)]
        parent = "palm"
        for k, (xyz, rpy) in enumerate(chain, start=1):
            child = f"finger{i}_link{k}"
            lo, hi = limits[i][k - 1]
            effort = efforts[i][k - 1]
            joints.append(Joint(f"finger{i}_joint{k}", parent, child, xyz, rpy, y, lo, hi, effort, 10.0))
            parent = child
        joints.append(Joint(f"finger{i}_tip_joint", parent, f"{names[i]}_tip", tip_offset[i]))
    tips = {names[i]: f"{names[i]}_tip" for i in range(1, 6)}
    return HandTable("wuji", tuple(joints), tips, 0.009)


TABLES = {"ability": _ability(), "wuji": _wuji()}
