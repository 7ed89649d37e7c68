"""MJCF of a kinematic table for simulation: a floating, position-actuated robot hand.

The palm is a free body welded to a mocap body ``target``: moving the mocap body
drives the wrist with a stiff but finite weld, as an arm would. Each actuated joint has a
position actuator (force limited to the joint's effort); each coupled joint follows its source
through a joint equality (q = offset + multiplier · q_source). Bodies, joints and actuators keep
the URDF's names (the palm body is the config's ``palm_link``, the actuators its actuated
joints), which is what ``hug sim`` expects of any robot MJCF. Collision geometry matches the
URDF's: capsules along the phalanges, a box palm, spheres named after the tip links.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from hug_grasp.robots.tables import HandTable, Joint
from hug_grasp.robots.text import numbers

KP = 8.0  # N m / rad: stiff enough to hold a 0.5 kg object against gravity at the fingertips


def _quat(rpy) -> str:
    x, y, z, w = Rotation.from_euler("xyz", rpy).as_quat()  # URDF rpy: extrinsic x, y, z
    return numbers([w, x, y, z])


def table_to_mjcf(table: HandTable, side: str = "right") -> str:
    children: dict[str, list[Joint]] = {}
    for j in table.joints:
        children.setdefault(j.parent, []).append(j)
    r = table.radius
    prefix = ""  # names as in the URDF and the config: the simulation attaches with its own prefix

    def body(link: str, depth: int) -> str:
        pad = "  " * depth
        out = ""
        kids = children.get(link, [])
        ends = [np.asarray(j.xyz, float) for j in kids if np.linalg.norm(j.xyz) > 1e-6]
        if link == "palm" or len(ends) > 1:
            pts = np.vstack([np.zeros(3), *ends])
            lo, hi = pts.min(0) - r, pts.max(0) + r
            mass = 0.3 if link == "palm" else 0.05
            box = f'pos="{numbers((lo + hi) / 2)}" size="{numbers((hi - lo) / 2)}"'
            out += f'{pad}<geom type="box" {box} mass="{mass}"/>\n'
        elif ends:
            segment = f'fromto="0 0 0 {numbers(ends[0])}" size="{r}"'
            out += f'{pad}<geom type="capsule" {segment} mass="0.02"/>\n'
        else:
            out += f'{pad}<geom name="{prefix}{link}" type="sphere" size="{r}" mass="0.005"/>\n'
        for j in kids:
            out += f'{pad}<body name="{prefix}{j.child}" pos="{numbers(j.xyz)}" quat="{_quat(j.rpy)}">\n'
            if j.axis is not None:
                out += (
                    f'{pad}  <joint name="{prefix}{j.name}" axis="{numbers(j.axis)}" '
                    f'range="{j.lower:.9g} {j.upper:.9g}"'
                    ' damping="0.05" armature="0.001"/>\n'
                )
            out += body(j.child, depth + 1)
            out += f"{pad}</body>\n"
        return out

    actuated = [j for j in table.joints if j.axis is not None and j.mimic is None]
    coupled = [j for j in table.joints if j.mimic is not None]
    actuators = "".join(
        f'    <position name="{prefix}{j.name}" joint="{prefix}{j.name}" kp="{KP}" '
        f'ctrlrange="{j.lower:.9g} {j.upper:.9g}" forcerange="{-j.effort:g} {j.effort:g}"/>\n'
        for j in actuated
    )
    # coupled: the joints with a mimic (the checker does not follow the filter above).
    equalities = "".join(
        f'    <joint joint1="{prefix}{j.name}" joint2="{prefix}{j.mimic[0]}" '  # pyright: ignore[reportOptionalSubscript]
        f'polycoef="{j.mimic[2]:.9g} {j.mimic[1]:.9g} 0 0 0" solref="0.005 1"/>\n'  # pyright: ignore[reportOptionalSubscript]
        for j in coupled
    )
    return (
        f'<mujoco model="{table.name}_{side}">\n'
        '  <compiler angle="radian"/>\n'
        # contype 2 / conaffinity 1: the hand touches the world (contype 1) but not itself.
        '  <default><geom contype="2" conaffinity="1" condim="4" friction="0.9 0.01 0.0001" solref="0.004 1"'
        ' rgba="0.75 0.75 0.8 1"/></default>\n'
        "  <worldbody>\n"
        f'    <body name="{prefix}target" mocap="true"/>\n'
        f'    <body name="{prefix}palm">\n      <freejoint name="{prefix}float"/>\n'
        + body("palm", 3)
        + "    </body>\n  </worldbody>\n"
        f'  <equality>\n    <weld body1="{prefix}palm" body2="{prefix}target" solref="0.01 1"/>\n'
        f"{equalities}  </equality>\n"
        f"  <actuator>\n{actuators}  </actuator>\n</mujoco>\n"
    )
