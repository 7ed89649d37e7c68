"""The MANO simulation hand of the benchmark, baked from a canonical hand (``aria2mesh hand bake``).

Geometry: every rest vertex belongs to the bone of its largest skinning weight; each phalanx is a
capsule from its joint toward its child joint (the fingertip for distal bones) whose radius is
the median distance of its vertices to that segment; the palm is the convex hull of the wrist
bone's vertices. Mass 0.4 kg in total at one uniform density (so split by volume).

Kinematics: bodies follow MANO's tree with frames parallel to the MANO frame at rest, so a MANO
local rotation *is* the quaternion of that body's ball joint, and the wrist (three slides plus a
ball) takes the MANO translation and global rotation directly. Every degree of freedom has a
critically damped position actuator (three per ball joint, one per axis of the rotation vector),
tuned from the joint-space inertia for a 2 ms step; bodies are gravity-compensated, as the paper's
hand is held by its wrist servo. The palm's contact is softer and has priority over the object's.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
import trimesh

from aria2mesh import __version__
from aria2mesh.assets import contact
from aria2mesh.assets.mjcf import numbers
from aria2mesh.io.atomic import atomic_path, write_json
from aria2mesh.io.canonical_hand import CanonicalHand

SIM_HAND_FORMAT, VERSION = "hug.sim_hand", 1
HAND_MASS_KG = 0.4
OMEGA = 150.0  # rad/s: servo bandwidth, inside the 2 ms step's stability limit
ARMATURE = 2e-4  # kg m^2 on finger dofs: lets the light phalanges take stiff, stable servos
JOINT_NAMES = (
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
CHILD = {1: 2, 2: 3, 4: 5, 5: 6, 7: 8, 8: 9, 10: 11, 11: 12, 13: 14, 14: 15}
TIP_OF = {3: 1, 6: 2, 9: 4, 12: 3, 15: 0}  # distal joint -> index into tip_vertex_ids
# Sliding friction of the hand's skin: 1.0, within measured human fingertip friction (~0.5-2 with
# material and moisture) and well below the 3.0 of DexGraspNet and GraspXL, so that success comes
# from the grasp's geometry rather than from sticky contacts. MuJoCo uses the larger of the two
# geoms' coefficients, so this is the hand-object friction.
SKIN_FRICTION = 1.0
BALL_RANGE_RAD = {"finger": 2.0, "thumb": 2.0, "wrist": np.pi}
AXES = "xyz"


@dataclass(frozen=True)
class HandGeometry:
    """Per-joint capsule (from, to, radius) in the joint's frame (== MANO frame offsets), the palm
    hull (vertices relative to the wrist) and the tip sites (relative to their distal joints)."""

    capsules: dict[int, tuple[np.ndarray, np.ndarray, float]]
    palm: trimesh.Trimesh
    tips: dict[int, np.ndarray]
    joints: np.ndarray


def _segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    t = np.clip((points - a) @ ab / (ab @ ab), 0, 1)
    return np.linalg.norm(points - (a + t[:, None] * ab), axis=1)


def hand_geometry(hand: CanonicalHand, mirror: bool = False) -> HandGeometry:
    flip = np.array([-1.0, 1.0, 1.0]) if mirror else np.ones(3)
    verts, joints = hand["rest_vertices"] * flip, hand["rest_joints"] * flip
    owner = hand["lbs_weights"].argmax(1)
    tips = {j: verts[hand["tip_vertex_ids"][k]] for j, k in TIP_OF.items()}
    capsules = {}
    for j in range(1, 16):
        a = joints[j]
        end = joints[CHILD[j]] if j in CHILD else tips[j]
        mine = verts[owner == j]
        radius = float(np.median(_segment_distance(mine, a, end))) if len(mine) >= 3 else 0.008
        direction = (end - a) / np.linalg.norm(end - a)
        if j in TIP_OF:  # the capsule's cap reaches the fingertip
            end = end - radius * direction
        capsules[j] = (np.zeros(3), end - joints[j], radius)
    palm = trimesh.Trimesh(verts[owner == 0] - joints[0]).convex_hull
    return HandGeometry(capsules, palm, {j: t - joints[j] for j, t in tips.items()}, joints)


def _capsule_volume(a: np.ndarray, b: np.ndarray, r: float) -> float:
    return float(np.pi * r * r * np.linalg.norm(b - a) + 4.0 / 3.0 * np.pi * r**3)


def hand_mjcf(geom: HandGeometry, name: str, palm_file: str) -> str:
    """The hand model as MJCF text (actuator gains are filled in by :func:`tune_actuators`)."""
    volume = geom.palm.volume + sum(_capsule_volume(*c) for c in geom.capsules.values())
    density = HAND_MASS_KG / volume
    root = ET.Element("mujoco", {"model": name})
    ET.SubElement(root, "compiler", {"angle": "radian", "meshdir": ".", "autolimits": "true"})
    ET.SubElement(root, "option", contact.OPTION)
    default = ET.SubElement(root, "default")
    hand_class = ET.SubElement(default, "default", {"class": "hand"})
    ET.SubElement(
        hand_class,
        "geom",
        {
            "density": f"{density:.9g}",
            "condim": "4",
            "friction": f"{SKIN_FRICTION:g} 0.01 0.0001",
            "solref": "0.004 1",
            "solimp": "0.95 0.99 0.001",
            "rgba": "0.93 0.76 0.64 1",
        },
    )
    ET.SubElement(hand_class, "joint", {"armature": f"{ARMATURE:g}", "damping": "0"})
    palm_class = ET.SubElement(hand_class, "default", {"class": "palm"})
    ET.SubElement(palm_class, "geom", {"solref": "0.01 1", "solimp": "0.9 0.95 0.002", "priority": "1"})
    asset = ET.SubElement(root, "asset")
    ET.SubElement(asset, "mesh", {"name": f"{name}_palm", "file": palm_file})
    world = ET.SubElement(root, "worldbody")
    bodies: dict[int, ET.Element] = {}
    palm = ET.SubElement(
        world,
        "body",
        {"name": f"{name}_wrist", "pos": numbers(geom.joints[0]), "childclass": "hand", "gravcomp": "1"},
    )
    for axis, vec in zip(AXES, np.eye(3), strict=True):
        ET.SubElement(
            palm,
            "joint",
            {
                "name": f"{name}_slide_{axis}",
                "type": "slide",
                "axis": numbers(vec),
                "range": "-2 2",
                "armature": "0",
            },
        )
    ET.SubElement(palm, "joint", {"name": f"{name}_wrist_ball", "type": "ball", "armature": "0"})
    ET.SubElement(
        palm, "geom", {"name": f"{name}_palm", "type": "mesh", "mesh": f"{name}_palm", "class": "palm"}
    )
    ET.SubElement(palm, "site", {"name": f"{name}_lm_wrist", "size": "0.003"})
    bodies[0] = palm
    parents = [-1, 0, 1, 2, 0, 4, 5, 0, 7, 8, 0, 10, 11, 0, 13, 14]
    for j in range(1, 16):
        body = ET.SubElement(
            bodies[parents[j]],
            "body",
            {
                "name": f"{name}_{JOINT_NAMES[j]}",
                "pos": numbers(geom.joints[j] - geom.joints[parents[j]]),
                "gravcomp": "1",
            },
        )
        kind = "thumb" if j >= 13 else "finger"
        ET.SubElement(
            body,
            "joint",
            {"name": f"{name}_{JOINT_NAMES[j]}_ball", "type": "ball", "range": f"0 {BALL_RANGE_RAD[kind]:g}"},
        )
        a, b, r = geom.capsules[j]
        ET.SubElement(
            body,
            "geom",
            {
                "name": f"{name}_{JOINT_NAMES[j]}_capsule",
                "type": "capsule",
                "fromto": numbers(np.concatenate([a, b])),
                "size": f"{r:.9g}",
            },
        )
        ET.SubElement(body, "site", {"name": f"{name}_lm_{JOINT_NAMES[j]}", "size": "0.003"})
        if j in geom.tips:
            ET.SubElement(
                body,
                "site",
                {"name": f"{name}_tip_{JOINT_NAMES[j][:-1]}", "pos": numbers(geom.tips[j]), "size": "0.003"},
            )
        bodies[j] = body
    actuator = ET.SubElement(root, "actuator")
    for axis in AXES:
        ET.SubElement(
            actuator,
            "position",
            {
                "name": f"{name}_act_slide_{axis}",
                "joint": f"{name}_slide_{axis}",
                "kp": "1",
                "ctrlrange": "-2 2",
            },
        )
    for j in range(16):
        joint = f"{name}_wrist_ball" if j == 0 else f"{name}_{JOINT_NAMES[j]}_ball"
        limit = BALL_RANGE_RAD["wrist" if j == 0 else ("thumb" if j >= 13 else "finger")]
        for axis, vec in zip(AXES, np.eye(3), strict=True):
            ET.SubElement(
                actuator,
                "position",
                {
                    "name": f"{name}_act_{JOINT_NAMES[j]}_{axis}",
                    "joint": joint,
                    "gear": numbers([*vec, 0, 0, 0]),
                    "kp": "1",
                    "ctrlrange": f"{-limit:g} {limit:g}",
                },
            )
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


def tune_actuators(xml_path: Path) -> str:
    """Critically damped gains from the joint-space inertia at rest: kp = m w^2, kv = 2 m w."""
    model = mujoco.MjModel.from_xml_path(str(xml_path))
    tree = ET.parse(xml_path)
    acts = {a.get("name"): a for a in tree.getroot().iter("position")}
    for i in range(model.nu):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, i)
        joint = model.actuator_trnid[i, 0]
        dof = model.jnt_dofadr[joint] + (
            int(np.argmax(np.abs(model.actuator_gear[i, :3])))
            if model.jnt_type[joint] == mujoco.mjtJoint.mjJNT_BALL
            else 0
        )
        m = float(model.dof_M0[dof] + model.dof_armature[dof])
        acts[name].set("kp", f"{m * OMEGA**2:.9g}")
        acts[name].set("kv", f"{2 * m * OMEGA:.9g}")
    ET.indent(tree.getroot())
    return ET.tostring(tree.getroot(), encoding="unicode") + "\n"


def joint_map(name: str, side: str, hand: CanonicalHand) -> dict:
    """How MANO quantities map onto the MJCF names (the JSON file next to the model)."""
    return {
        "side": side,
        "model": f"{side}/hand.xml",
        "wrist_slides": [f"{name}_slide_{a}" for a in AXES],
        "wrist_slide_actuators": [f"{name}_act_slide_{a}" for a in AXES],
        "ball_joints": [f"{name}_wrist_ball"] + [f"{name}_{JOINT_NAMES[j]}_ball" for j in range(1, 16)],
        "ball_actuators": [[f"{name}_act_{JOINT_NAMES[j]}_{a}" for a in AXES] for j in range(16)],
        "landmark_sites": _landmark_sites(name),
        "fingertip_sites": [f"{name}_tip_{f}" for f in ("thumb", "index", "middle", "ring", "pinky")],
        "palm_geom": f"{name}_palm",
        "rest_wrist_position": (hand["rest_joints"][0] * ([-1, 1, 1] if side != hand.side else 1)).tolist(),
        "notes": "ball joint quaternion (w,x,y,z) = MANO local rotation; slides = wrist position minus "
        "rest_wrist_position; ball actuators servo the rotation-vector components",
    }


def _landmark_sites(name: str) -> list[str]:
    mano16 = [f"{name}_lm_{n}" for n in JOINT_NAMES]
    tips = [f"{name}_tip_{f}" for f in ("thumb", "index", "middle", "ring", "pinky")]
    stack = mano16 + tips
    order = [0, 13, 14, 15, 16, 1, 2, 3, 17, 4, 5, 6, 18, 10, 11, 12, 19, 7, 8, 9, 20]
    return [stack[i] for i in order]


def bake_hand(hand: CanonicalHand, out: Path) -> dict:
    """Write ``out/{right,left}/hand.xml`` (+ palm mesh) and ``out/hand.json``."""
    sides = {}
    for side in ("right", "left"):
        geom = hand_geometry(hand, mirror=side != hand.side)
        folder = out / side
        folder.mkdir(parents=True, exist_ok=True)
        with atomic_path(folder / "palm.stl") as tmp:
            geom.palm.export(tmp, file_type="stl")
        name = f"{side}_hand"
        xml_path = folder / "hand.xml"
        with atomic_path(xml_path) as tmp:
            tmp.write_text(hand_mjcf(geom, name, "palm.stl"))
        tuned = tune_actuators(xml_path)
        with atomic_path(xml_path) as tmp:
            tmp.write_text(tuned)
        sides[side] = joint_map(name, side, hand)
    doc = {
        "format": SIM_HAND_FORMAT,
        "version": VERSION,
        "hand_checksum": hand.checksum,
        "canonical_side": hand.side,
        "mass_kg": HAND_MASS_KG,
        "timestep_s": contact.TIMESTEP,
        "sides": sides,
        "created_by": f"aria2mesh {__version__}",
    }
    write_json(out / "hand.json", doc)
    return doc
