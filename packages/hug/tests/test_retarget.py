"""Robot hands and retargeting: our descriptions against the vendors', reachable grasps solved to
the millimetre with limits and couplings kept, the MANO-to-robot frame chain, one-line errors."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import torch
from click.testing import CliRunner
from scipy.spatial.transform import Rotation

from hug_grasp.cli import main
from hug_grasp.io.canonical_hand import load_canonical_hand
from hug_grasp.io.grasps import Grasps, write_grasps
from hug_grasp.io.robot_grasps import read_robot_grasps
from hug_grasp.retarget.grasps import retarget_grasps
from hug_grasp.retarget.mano import palm_poses
from hug_grasp.retarget.solver import RobotHand, retarget
from hug_grasp.robots.config import load_robot_hand, write_shipped
from hug_grasp.robots.kinematics import TreeKinematics

VENDOR = Path(__file__).resolve().parents[3] / ".." / "shared" / "reference" / "robot_hands"
VENDOR_URDF = {
    "ability": (VENDOR / "ability_hand" / "dex-urdf" / "ability_hand_right.urdf", ""),
    "wuji": (VENDOR / "wuji_hand" / "urdf" / "right.urdf", "right_"),
}


def random_q(hand: RobotHand, n: int, seed: int = 0) -> np.ndarray:
    g = torch.Generator().manual_seed(seed)
    fractions = torch.rand(n, len(hand.lower), generator=g, dtype=torch.float64).numpy()
    return hand.lower + (hand.upper - hand.lower) * fractions


def test_shipped_files_match_the_tables(tmp_path: Path) -> None:
    """The checked-in URDF and JSON files are what ``python -m hug_grasp.robots.config`` writes."""
    shipped = Path(load_robot_hand("ability").path).parent
    for path in write_shipped(tmp_path):
        assert path.read_text() == (shipped / path.name).read_text(), f"{path.name} is stale"


@pytest.mark.parametrize("name", ["ability", "wuji"])
def test_descriptions_agree_with_the_vendors(name: str) -> None:
    urdf, prefix = VENDOR_URDF[name]
    if not urdf.is_file():
        pytest.skip(f"{urdf} absent")
    hand = RobotHand(load_robot_hand(name))
    vendor = TreeKinematics(urdf.read_text(), str(urdf))
    assert [prefix + j for j in hand.kin.joint_names] == vendor.joint_names
    q_full = hand.full(random_q(hand, 500))  # couplings applied, as the vendor's mimic joints
    tips = list(hand.config.tip_links.values())
    vendor_tips = [prefix + (f"finger{i + 1}_tip_link" if name == "wuji" else t) for i, t in enumerate(tips)]
    ours = hand.kin.points(q_full, tips)
    theirs = vendor.points(q_full, vendor_tips)
    assert float(np.linalg.norm(ours - theirs, axis=-1).max()) < 0.002  # 2 mm
    # The joints' torque limits too: the simulated hand is as strong as the vendor says, no more.
    shipped = _efforts(hand.config.urdf.read_text(), "")
    assert shipped == _efforts(urdf.read_text(), prefix)
    assert shipped


def _efforts(urdf_text: str, prefix: str) -> dict[str, float]:
    """Joint name (prefix removed) -> <limit effort>, for every joint that has one."""
    import xml.etree.ElementTree as ET

    root = ET.fromstring(urdf_text)
    return {
        j.get("name").removeprefix(prefix): float(j.find("limit").get("effort"))
        for j in root.iter("joint")
        if j.find("limit") is not None and j.find("limit").get("effort") is not None
    }


@pytest.mark.parametrize("name", ["ability", "wuji"])
def test_reachable_targets_are_reached_within_limits(name: str) -> None:
    hand = RobotHand(load_robot_hand(name))
    truth = random_q(hand, 64, seed=1)
    result = retarget(hand, hand.points(truth))
    tips = [hand.links.index(link) for link in hand.tip_links]
    assert result.error_m[:, tips].max() <= 0.003
    assert (result.q >= hand.config.lower).all()
    assert (result.q <= hand.config.upper).all()
    names = hand.kin.joint_names
    for c in hand.config.coupled:  # couplings hold exactly in the full joint vector
        source = result.q_full[:, names.index(c.source)]
        assert np.allclose(result.q_full[:, names.index(c.name)], c.multiplier * source + c.offset)


def grasps_from_robot(hand: RobotHand, mano, q: np.ndarray, seed: int = 0) -> Grasps:
    """MANO grasps whose correspondence landmarks are the robot's own link points, with the robot
    hand at random poses: the MANO wrist is set so that T_palm * T_palm_robot is that pose."""
    rng = np.random.default_rng(seed)
    n = len(q)
    T_robot = np.tile(np.eye(4), (n, 1, 1))
    T_robot[:, :3, :3] = Rotation.random(n, random_state=seed).as_matrix()
    T_robot[:, :3, 3] = rng.normal(size=(n, 3)) * 0.2 + [0, 0, 0.6]
    T_palm = T_robot @ np.linalg.inv(hand.config.T_palm_robot)
    W = T_palm[:, :3, :3] @ np.asarray(mano["palm_axes"]).T
    offset = np.asarray(mano["palm_origin"]) - np.asarray(mano["rest_joints"])[0]
    wrist = T_palm[:, :3, 3] - W @ offset
    if hand.config.retarget["method"] == "vector":  # the palm frame anchored at the wrist joint
        wrist = T_palm[:, :3, 3]
    landmarks = rng.normal(size=(n, 21, 3))
    points = hand.points(q)
    for k, c in enumerate(hand.config.correspondences):
        landmarks[:, c.landmark] = (
            np.einsum("nij,nj->ni", T_robot[:, :3, :3], points[:, k]) + T_robot[:, :3, 3]
        )
    return Grasps(
        wrist,
        W,
        np.tile(np.eye(3), (n, 15, 1, 1)),
        landmarks,
        frame="world",
        hand_checksum=mano.checksum,
        side="right",
    )


@pytest.mark.parametrize("name", ["ability", "wuji"])
def test_mano_grasps_made_from_the_robot_retarget_to_it(tmp_path: Path, write_hand, name: str) -> None:
    write_hand(tmp_path / "hand.npz", kinematic=True)
    mano = load_canonical_hand(tmp_path / "hand.npz")
    hand = RobotHand(load_robot_hand(name))
    truth = random_q(hand, 16, seed=2)
    grasps = grasps_from_robot(hand, mano, truth)
    out = retarget_grasps(grasps, mano, hand, palm="fixed")  # fingertip matching: exact
    assert out.tip_error_m.max() <= 0.003
    assert out.reachable.all()
    free = retarget_grasps(grasps, mano, hand)  # the default, free palm: as exact on reachable targets
    assert free.tip_error_m.max() <= 0.003
    assert free.reachable.all()
    # The frame chain: the (wrist-anchored) palm pose times T_palm_robot is the robot pose.
    palm = palm_poses(grasps, mano)
    palm[:, :3, 3] = grasps.wrist_position
    assert np.allclose(palm @ hand.config.T_palm_robot, out.T_robot, atol=1e-9)
    # The pre-grasp is the config's offset, expressed in the robot hand frame.
    assert np.allclose((np.linalg.inv(out.T_robot) @ out.T_pregrasp)[:, :3, 3], hand.config.pregrasp_offset)


def test_cli_writes_flags_and_refuses(tmp_path: Path, write_hand) -> None:
    write_hand(tmp_path / "hand.npz", kinematic=True)
    mano = load_canonical_hand(tmp_path / "hand.npz")
    hand = RobotHand(load_robot_hand("ability"))
    grasps = grasps_from_robot(hand, mano, random_q(hand, 4, seed=3))
    grasps.landmarks[0, 8] += [0.3, 0, 0]  # the index tip 30 cm off: unreachable
    write_grasps(tmp_path / "g.grasps.npz", grasps)
    run = CliRunner().invoke
    base = ["retarget", "--grasps", str(tmp_path / "g.grasps.npz"), "--mano", str(tmp_path / "hand.npz")]
    result = run(main, [*base, "--robot-hand", "ability", "-o", str(tmp_path / "out.npz")])
    assert result.exit_code == 0, result.output
    out = read_robot_grasps(tmp_path / "out.npz")
    assert out.reachable.tolist() == [False, True, True, True]
    assert "1 grasps unreachable" in result.output
    # The residual is reported, not hidden: 30 cm off, of which the (default) free palm makes up
    # at most 3 cm and the finger's reach some.
    assert out.tip_error_m[0, 1] > 0.15
    assert out.joint_names == hand.config.joints
    assert out.q.shape == (4, 6)

    result = run(main, [*base, "--robot-hand", "shadow", "-o", str(tmp_path / "x.npz")])
    assert result.exit_code == 2
    assert "expected ability, wuji or a hug.robot_hand JSON file" in result.output
    config = json.loads(Path(hand.config.path).read_text())
    config["tip_links"]["index"] = "index_fingernail"
    shutil.copy(hand.config.urdf, tmp_path / hand.config.urdf.name)
    (tmp_path / "broken.json").write_text(json.dumps(config))
    result = run(main, [*base, "--robot-hand", str(tmp_path / "broken.json"), "-o", str(tmp_path / "x.npz")])
    assert result.exit_code == 2
    assert "no link 'index_fingernail'" in result.output
    assert "Traceback" not in result.output
    assert not (tmp_path / "x.npz").exists()
    result = run(main, [*base, "--robot-hand", "ability", "--max-error", "-1", "-o", str(tmp_path / "x.npz")])
    assert result.exit_code == 2
    assert "--max-error" in result.output
    assert not (tmp_path / "x.npz").exists()


def vendor_ability(tmp_path: Path) -> RobotHand:
    """A config for the vendor's own Ability URDF (the one dex-retargeting loads), fingertips only."""
    urdf, _ = VENDOR_URDF["ability"]
    if not urdf.is_file():
        pytest.skip(f"{urdf} absent")
    doc = json.loads(Path(load_robot_hand("ability").path).read_text())
    shutil.copytree(urdf.parent, tmp_path / "vendor")  # a config's files stay in its folder
    doc["description"]["urdf"] = f"vendor/{urdf.name}"
    doc["palm_link"] = "base_link"
    doc["correspondences"] = [c for c in doc["correspondences"] if c["link"].endswith("_tip")]
    (tmp_path / "vendor_ability.json").write_text(json.dumps(doc))
    return RobotHand(load_robot_hand(str(tmp_path / "vendor_ability.json")))


def test_no_worse_than_dex_retargeting(tmp_path: Path) -> None:
    """Same vendor URDF, same fingertip targets (from random reachable joint angles): our
    fingertip error is no worse than dex-retargeting's position optimiser."""
    pytest.importorskip("dex_retargeting")
    from dex_retargeting.retargeting_config import RetargetingConfig

    hand = vendor_ability(tmp_path)
    targets = hand.points(random_q(hand, 24, seed=4))  # (24, 5, 3) in base_link
    ours = retarget(hand, targets).error_m
    config = RetargetingConfig(
        type="position",
        urdf_path=str(hand.config.urdf),
        target_joint_names=hand.config.joints,
        target_link_names=list(hand.config.tip_links.values()),
        target_link_human_indices=np.arange(5),
        low_pass_alpha=1.0,
    )
    dex = config.build()
    names = dex.joint_names
    theirs = []
    for t in targets:
        q = dex.retarget(t)
        q_full = np.array([[q[names.index(name)] for name in hand.kin.joint_names]])
        tips = hand.kin.points(q_full, list(hand.config.tip_links.values()), "base_link")[0]
        theirs.append(np.linalg.norm(tips - t, axis=1))
    theirs = np.array(theirs)
    assert ours.mean() <= theirs.mean() + 1e-4
    assert ours.max() <= max(theirs.max(), 0.003)


def test_sequences_warm_start_and_smooth(tmp_path: Path, write_hand) -> None:
    """A smooth joint trajectory retargeted frame by frame: tracked, and alpha < 1 smooths it."""
    write_hand(tmp_path / "hand.npz", kinematic=True)
    mano = load_canonical_hand(tmp_path / "hand.npz")
    hand = RobotHand(load_robot_hand("ability"))
    s = np.linspace(0, 1, 12)[:, None]
    q = hand.lower + (hand.upper - hand.lower) * (0.2 + 0.5 * s)  # a straight sweep through the range
    grasps = grasps_from_robot(hand, mano, q)
    tracked = retarget_grasps(grasps, mano, hand, sequence=True)
    assert tracked.tip_error_m.max() <= 0.003
    smoothed = retarget_grasps(grasps, mano, hand, sequence=True, alpha=0.5)
    assert np.abs(np.diff(smoothed.q, axis=0)).max() < np.abs(np.diff(tracked.q, axis=0)).max()


def test_hand_words_say_which_hand() -> None:
    """--robot-hand names the robot hand, --mano the MANO hand file; --hand, which meant either
    in pre-releases, is gone."""
    help_text = CliRunner().invoke(main, ["retarget", "--help"]).output
    assert "--robot-hand" in help_text
    assert "--mano" in help_text
    assert "--hand " not in help_text
    old = CliRunner().invoke(main, ["retarget", "--grasps", "g.npz", "--hand", "ability"])
    assert old.exit_code == 2
    assert "No such option '--hand'" in old.output


@pytest.mark.parametrize("name", ["ability", "wuji"])
def test_a_free_palm_reaches_targets_the_fixed_offset_cannot(name: str) -> None:
    """Targets the robot reaches only from a palm 1.5 cm and 10 deg away from the offset: with the
    palm fixed the fingertips stay centimetres off; with the palm free they are reached (the
    correction is found), and it stays within its limits."""
    from scipy.spatial.transform import Rotation

    from hug_grasp.retarget.palm import PalmFreedom, retarget_palm_free

    hand = RobotHand(load_robot_hand(name))
    truth = random_q(hand, 16, seed=5)
    rng = np.random.default_rng(5)
    R = Rotation.from_rotvec(rng.normal(size=(16, 3)) * 0.1).as_matrix()  # about 10 deg
    tau = rng.normal(size=(16, 3))
    tau *= 0.015 / np.linalg.norm(tau, axis=1, keepdims=True)
    targets = np.einsum("bij,blj->bli", R, hand.points(truth)) + tau[:, None]
    tips = [hand.links.index(link) for link in hand.tip_links]
    fixed = retarget(hand, targets).error_m[:, tips].max(1)
    free, C = retarget_palm_free(hand, targets)
    reached = free.error_m[:, tips].max(1)
    assert np.median(fixed) > 0.008, (np.median(fixed), np.median(reached))
    assert np.median(reached) < 0.004, (np.median(fixed), np.median(reached))
    assert (np.linalg.norm(C[:, :3, 3], axis=1) <= PalmFreedom().max_shift_m + 1e-9).all()
    assert (
        np.degrees(Rotation.from_matrix(C[:, :3, :3]).magnitude()) <= PalmFreedom().max_turn_deg + 1e-6
    ).all()
