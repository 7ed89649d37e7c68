"""aria2mano's canonical hand -> aria2mesh's simulation hand, checked against LBS posing.

Cross-package through files only: the hand is exported by the aria2mano CLI and baked by the
aria2mesh CLI; aria2mesh's own numpy LBS (from the canonical-hand file) is the reference.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from aria2mesh.io.canonical_hand import load_canonical_hand
from aria2mesh.sim.lbs import pose_hand


def cli(name: str, *args: str) -> None:
    exe = Path(sys.executable).parent / name
    subprocess.run([str(exe) if exe.exists() else name, *args], check=True, capture_output=True, timeout=300)


@pytest.fixture(scope="module")
def baked(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("hand")
    for side in ("right", "left"):
        cli("aria2mano", "hand", "export", "--side", side, "-o", str(root / f"{side}.npz"))
    cli("aria2mesh", "hand", "bake", str(root / "right.npz"), "-o", str(root / "sim"))
    return root


def set_pose(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    mapping: dict,
    wrist_rot: np.ndarray,
    fingers: np.ndarray,
    wrist_pos: np.ndarray,
) -> None:
    def adr(joint: str) -> int:
        return model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint)]

    for k, joint in enumerate(mapping["wrist_slides"]):
        data.qpos[adr(joint)] = wrist_pos[k] - mapping["rest_wrist_position"][k]
    for joint, rot in zip(mapping["ball_joints"], [wrist_rot, *fingers], strict=True):
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, rot.ravel())
        data.qpos[adr(joint) : adr(joint) + 4] = quat


@pytest.mark.parametrize("side", ["right", "left"])
def test_forward_kinematics_matches_lbs(baked: Path, side: str) -> None:
    doc = json.loads((baked / "sim" / "hand.json").read_text())
    assert doc["format"] == "hug.sim_hand"
    mapping = doc["sides"][side]
    model = mujoco.MjModel.from_xml_path(str(baked / "sim" / mapping["model"]))
    assert abs(model.body_subtreemass[1] - 0.4) < 1e-6
    data = mujoco.MjData(model)
    hand = load_canonical_hand(baked / f"{side}.npz")  # the reference for this side
    rng = np.random.default_rng(0)
    n = 25
    wrist = Rotation.random(n, random_state=2).as_matrix()
    fingers = Rotation.from_rotvec(rng.normal(size=(n * 15, 3)) * 0.5).as_matrix().reshape(n, 15, 3, 3)
    wrist_pos = rng.normal(size=(n, 3)) * 0.2
    expected = pose_hand(hand, wrist, fingers, wrist_pos).landmarks
    sites = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, s) for s in mapping["landmark_sites"]]
    for b in range(n):
        set_pose(model, data, mapping, wrist[b], fingers[b], wrist_pos[b])
        mujoco.mj_kinematics(model, data)
        assert np.linalg.norm(data.site_xpos[sites] - expected[b], axis=1).max() < 1e-3


def test_random_targets_stay_stable(baked: Path) -> None:
    doc = json.loads((baked / "sim" / "hand.json").read_text())
    model = mujoco.MjModel.from_xml_path(str(baked / "sim" / doc["sides"]["right"]["model"]))
    assert model.opt.timestep == 0.002
    data = mujoco.MjData(model)
    rng = np.random.default_rng(1)
    lo, hi = model.actuator_ctrlrange.T
    balls = [
        j
        for j in range(model.njnt)
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_BALL and model.jnt_limited[j]
    ]
    worst = 0.0
    for step in range(5000):  # 10 s
        if step % 250 == 0:
            data.ctrl[:] = rng.uniform(lo, hi) * 0.6
            data.ctrl[:3] = rng.uniform(-0.3, 0.3, 3)
        mujoco.mj_step(model, data)
        for j in balls:
            q = data.qpos[model.jnt_qposadr[j] : model.jnt_qposadr[j] + 4]
            worst = max(worst, 2 * np.arccos(min(1.0, abs(q[0]))) - model.jnt_range[j, 1])
    assert np.isfinite(data.qpos).all()
    assert np.isfinite(data.qvel).all()
    assert np.abs(data.qvel).max() < 50
    assert worst < 0.05  # radians past a ball joint's limit, at most (soft constraints)
    # With the fingers relaxed, the wrist servo settles on its target within half a second.
    data.ctrl[3:] = 0.0
    mujoco.mj_step(model, data, 250)
    assert np.abs(data.qpos[:3] - data.ctrl[:3]).max() < 5e-4
