"""URDF text of a kinematic table (``hug_grasp.robots.tables``), with simple collision geometry.

Every link gets a cylinder along the segment from its origin to its child's joint origin (a
phalanx), the palm a box spanning its children's joint origins. Masses and inertias are nominal
(20 g per phalanx, 300 g palm): the hand is position-controlled, and no shipped consumer reads them.
"""

from __future__ import annotations

import numpy as np

from hug_grasp.robots.tables import HandTable, Joint
from hug_grasp.robots.text import numbers


def _segment_rpy(v: np.ndarray) -> tuple[float, float, float]:
    """rpy rotating +z onto the direction of ``v`` (URDF cylinders lie along z)."""
    d = v / np.linalg.norm(v)
    pitch = float(np.arctan2(np.hypot(d[0], d[1]), d[2]))
    yaw = float(np.arctan2(d[1], d[0]))
    # R = Rz(yaw) Ry(pitch): z -> (sin p cos y, sin p sin y, cos p)
    return 0.0, pitch, yaw


def _inertial(mass: float) -> str:
    i = mass * 1e-4
    return (
        f'    <inertial><mass value="{mass}"/><origin xyz="0 0 0"/>'
        f'<inertia ixx="{i}" iyy="{i}" izz="{i}" ixy="0" ixz="0" iyz="0"/></inertial>\n'
    )


def _link(name: str, children: list[Joint], radius: float) -> str:
    body = f'  <link name="{name}">\n'
    ends = [np.asarray(j.xyz, float) for j in children if np.linalg.norm(j.xyz) > 1e-6]
    if name == "palm" or len(ends) > 1:  # a box over the children's origins (and the link origin)
        pts = np.vstack([np.zeros(3), *ends])
        lo, hi = pts.min(0) - radius, pts.max(0) + radius
        body += _inertial(0.3)
        body += (
            f'    <collision><origin xyz="{numbers((lo + hi) / 2)}"/>'
            f'<geometry><box size="{numbers(hi - lo)}"/></geometry></collision>\n'
        )
    elif ends:
        v = ends[0]
        body += _inertial(0.02)
        body += (
            f'    <collision><origin xyz="{numbers(v / 2)}" rpy="{numbers(_segment_rpy(v))}"/>'
            f'<geometry><cylinder radius="{radius}" length="{np.linalg.norm(v):.9g}"/></geometry>'
            "</collision>\n"
        )
    else:  # a tip frame: a small sphere
        body += _inertial(0.005)
        body += f'    <collision><geometry><sphere radius="{radius}"/></geometry></collision>\n'
    return body + "  </link>\n"


def _joint(j: Joint) -> str:
    kind = "fixed" if j.axis is None else "revolute"
    text = (
        f'  <joint name="{j.name}" type="{kind}">\n    <parent link="{j.parent}"/>\n'
        f'    <child link="{j.child}"/>\n'
        f'    <origin xyz="{numbers(j.xyz)}" rpy="{numbers(j.rpy)}"/>\n'
    )
    if j.axis is not None:
        text += f'    <axis xyz="{numbers(j.axis)}"/>\n'
        text += (
            f'    <limit lower="{j.lower:.9g}" upper="{j.upper:.9g}" effort="{j.effort:g}"'
            f' velocity="{j.velocity:g}"/>\n'
        )
    if j.mimic is not None:
        source, multiplier, offset = j.mimic
        text += f'    <mimic joint="{source}" multiplier="{multiplier:.9g}" offset="{offset:.9g}"/>\n'
    return text + "  </joint>\n"


def table_to_urdf(table: HandTable, side: str = "right") -> str:
    """The URDF of a hand table; links in tree order, the root ``palm`` first."""
    children: dict[str, list[Joint]] = {}
    for j in table.joints:
        children.setdefault(j.parent, []).append(j)
    links = ["palm", *(j.child for j in table.joints)]
    text = (
        f'<?xml version="1.0"?>\n<!-- {table.name} hand ({side}), written by hug from '
        "hug_grasp.robots.tables; frame: conventions.md section 7 -->\n"
        f'<robot name="{table.name}_{side}">\n'
    )
    text += "".join(_link(name, children.get(name, []), table.radius) for name in links)
    text += "".join(_joint(j) for j in table.joints)
    return text + "</robot>\n"
