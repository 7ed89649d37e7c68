"""hug predict and its inputs: RGB-D frame checks, the model view, grasps out, one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np
import pytest
import torch
from click.testing import CliRunner

import hug_grasp
from hug_grasp.cli import main
from hug_grasp.data.normalise import Normaliser
from hug_grasp.evaluation.bench import draw_summary, lifters_first
from hug_grasp.io.canonical_hand import load_canonical_hand
from hug_grasp.io.checkpoint import save_checkpoint
from hug_grasp.io.grasps import Grasps, read_grasps
from hug_grasp.io.rgbd_frame import model_view, read_rgbd_frame
from hug_grasp.model.hug_model import HugConfig, HugModel
from hug_grasp.prediction.frame import predict_frame
from hug_grasp.prediction.loading import open_checkpoint
from hug_grasp.prediction.numpy_predictor import NumpyPredictor
from hug_grasp.prediction.ranking import geometric_scores

H, W = 240, 320
K = np.array([[300.0, 0, 159.5], [0, 300.0, 119.5], [0, 0, 1]])


def scene_depth() -> np.ndarray:
    """A table plane at 0.8 m with a 10 cm box at 0.6 m in the middle of the image."""
    depth = np.full((H, W), 0.8, np.float32)
    depth[90:150, 130:190] = 0.6
    return depth


def write_frame(path: Path, **changes) -> Path:
    rng = np.random.default_rng(0)
    arrays = {
        "rgb": rng.integers(0, 255, (H, W, 3), dtype=np.uint8),
        "depth": scene_depth(),
        "K": K,
        "T_world_camera": np.eye(4),
    }
    arrays.update(changes)
    arrays = {k: v for k, v in arrays.items() if v is not None}
    header = {"format": "hug.rgbd_frame", "version": 1, "scene": "s", "clicks": {"box": [160, 120]}}
    np.savez(path, header=np.array(json.dumps(header)), **arrays)
    return path


@pytest.fixture(name="checkpoint")
def checkpoint_fixture(tmp_path: Path, write_hand, tiny_config) -> Path:
    """An untrained tiny model whose statistics put the wrist 8 cm above the query point."""
    return write_checkpoint(tmp_path, write_hand, tiny_config())


def write_checkpoint(tmp_path: Path, write_hand, cfg: HugConfig) -> Path:
    tmp_path.mkdir(parents=True, exist_ok=True)
    write_hand(tmp_path / "hand.npz", kinematic=True)
    hand = load_canonical_hand(tmp_path / "hand.npz")
    torch.manual_seed(0)
    model = HugModel(cfg)
    mean = torch.zeros(99)
    mean[:3] = torch.tensor([0.0, -0.08, 0.0])
    mean[3:9] = torch.tensor([1.0, 0, 0, 0, 1, 0])
    mean[9:] = torch.tensor([1.0, 0, 0, 0, 1, 0]).repeat(15)
    norm = Normaliser(mean, torch.full((99,), 0.01))
    return save_checkpoint(
        tmp_path / "ckpt",
        model.state_dict(),
        model.cfg,
        norm,
        hand.checksum,
        side=hand.side,
        hand_file=tmp_path / "hand.npz",
    )


def run(*args: str):
    return CliRunner().invoke(main, list(args))


def test_model_view_keeps_the_click_and_intrinsics(tmp_path: Path) -> None:
    frame = read_rgbd_frame(write_frame(tmp_path / "f.npz"))
    view = model_view(frame, (160, 120))
    assert view.image.shape == (224, 224, 3)
    assert view.depth.shape == (224, 224)
    u, v = view.click
    assert view.depth[v, u] == pytest.approx(0.6)  # still on the box
    # The same 3-D point projects to corresponding pixels in the frame and in the view.
    p = np.array([0.03, -0.02, 0.6])
    src = (K @ p)[:2] / p[2]
    dst = (view.K @ p)[:2] / p[2]
    x0, y0, side = view.window
    assert np.allclose((src - [x0, y0] + 0.5) * 224 / side - 0.5, dst)


def test_predict_writes_valid_grasps_summary_and_overlay(tmp_path: Path, checkpoint: Path) -> None:
    frame = write_frame(tmp_path / "f.npz")
    out = tmp_path / "pred"
    result = run(
        "predict",
        "--rgbd",
        str(frame),
        "--click",
        "160,120",
        "--checkpoint",
        str(checkpoint),
        "-k",
        "6",
        "--steps",
        "4",
        "--rank",
        "-o",
        str(out),
    )
    assert result.exit_code == 0, result.output
    grasps = read_grasps(out / "grasps.grasps.npz")  # the format's own checks: rotations, shapes
    assert len(grasps) == 6
    assert grasps.frame == "camera"
    R = np.concatenate([grasps.wrist_rotation, grasps.finger_rotations.reshape(-1, 3, 3)])
    assert np.abs(R @ R.transpose(0, 2, 1) - np.eye(3)).max() < 1e-5
    clicked = np.array([(160 - K[0, 2]) / K[0, 0] * 0.6, (120 - K[1, 2]) / K[1, 1] * 0.6, 0.6])
    assert (np.linalg.norm(grasps.wrist_position - clicked, axis=1) < 0.3).all()
    assert list(grasps.object_id) == ["box"] * 6  # named through the header's click
    summary = json.loads((out / "prediction.json").read_text())
    assert summary["checkpoint"] == str(checkpoint)
    assert summary["checkpoint_origin"] == "--checkpoint"
    assert (
        summary["checkpoint_weights_sha256"]
        == json.loads((checkpoint / "config.json").read_text())["files"]["model.safetensors"]
    )
    scores = [g["score"] for g in summary["grasps"]]
    assert summary["ranked"]
    assert scores == sorted(scores, reverse=True)
    overlay = cv2.imread(str(out / "overlay.png"))[..., ::-1]
    assert overlay.shape == (480, 640 + 4 + 480, 3)  # the frame at 480 high, a 480 x 480 zoom
    zoom = overlay[:, 644:]
    green = (zoom[..., 1] > 150) & (zoom[..., 0] < 100) & (zoom[..., 2] < 120)
    assert green.sum() > 50  # the best hand, drawn in its rank colour on the zoom
    view = cv2.imread(str(out / "view3d.png"))
    # two views, a 3-line legend
    assert view.shape[1] == 840
    assert view.shape[0] == 420 + 22 * 4 + 8


def test_3d_view_orbits_about_up() -> None:
    """Up points up in both views, the query point sits in each view's centre, the first ranked
    hand is drawn green, and the points keep their colours."""
    from hug_grasp.drawing.view3d import _turn, draw_3d_view

    up = np.array([0.0, -0.8, -0.6])  # a camera looking down at 37 degrees
    for azimuth in (60.0, -60.0):
        turn = _turn(up, azimuth, 25.0)
        np.testing.assert_allclose(turn @ turn.T, np.eye(3), atol=1e-12)
        assert (turn @ up)[1] < -0.85  # "down" is the image's second axis: up is drawn up
    depth, K = scene_depth(), np.array([[300.0, 0, 159.5], [0, 300.0, 119.5], [0, 0, 1]])
    rgb = np.zeros((240, 320, 3), np.uint8)
    rgb[..., 2] = 200  # blue points
    query = np.array([(160 - K[0, 2]) / K[0, 0] * 0.6, (120 - K[1, 2]) / K[1, 1] * 0.6, 0.6])
    hands = np.tile(query + np.array([0.0, 0.0, -0.05]), (2, 21, 1)) + np.linspace(0, 0.04, 21)[None, :, None]
    picture = draw_3d_view(depth, rgb, K, hands, query, best_first=True, up=np.array([0.0, -1.0, 0.0]))
    assert picture.shape == (420 + 22 * 3 + 8, 840, 3)  # the views, then a 2-line legend
    picture = picture[:420]
    assert ((picture[..., 2] > 150) & (picture[..., 0] < 60)).sum() > 2000  # the blue cloud
    assert (
        (picture[..., 1] > 180) & (picture[..., 0] < 100) & (picture[..., 2] < 100)
    ).sum() > 20  # green hand
    for centre in ((210, 210), (210, 630)):
        patch = picture[centre[0] - 3 : centre[0] + 4, centre[1] - 3 : centre[1] + 4]
        assert ((patch[..., 0] > 200) & (patch[..., 1] < 80)).any()  # the red cross at the query


def test_ranking_prefers_the_palm_at_the_object() -> None:
    """Three hands before the box face (0.6 m): the palm 4 cm off it, the palm 1 cm off it, and
    the palm 1 cm off the table beside it. The score is minus the palm landmarks' mean distance to
    the box's points (not the table's), so the one at the box ranks first; the diagnostics say
    where the fingertips and landmarks are."""
    from hug_grasp.prediction.ranking import PALM, observed_points

    depth = scene_depth()
    cloud = observed_points(depth, K)
    box = cloud[cloud[:, 2] < 0.7]
    hands = np.zeros((3, 21, 3))
    hands[:] = [0.0, 0.0, 0.56]  # every landmark 4 cm in front of the box face
    hands[1, list(PALM), 2] = 0.59  # the palm 1 cm off the box
    hands[2] = [0.25, 0.0, 0.79]  # beside the box, 1 cm off the table (in front of it)
    hands[2, 4:, 2] = 0.815  # its fingers 1.5 cm into the table
    scores = geometric_scores(hands, depth, K, box)
    assert scores[1].score > scores[0].score > scores[2].score
    assert scores[1].palm_m == pytest.approx(0.01, abs=2e-3)
    assert scores[0].palm_m == pytest.approx(0.04, abs=2e-3)
    assert scores[1].contact_m == pytest.approx(0.04, abs=2e-3)  # the fingertips stayed 4 cm off
    assert scores[2].penetration_m == pytest.approx(0.015, abs=1e-6)


def test_nearest_distances_agree_with_a_kd_tree() -> None:
    """The ranking's brute-force nearest distances against SciPy's k-d tree, on a cloud split
    over several chunks, queries near it and far from it."""
    from scipy.spatial import cKDTree

    from hug_grasp.prediction.ranking import nearest_distances

    rng = np.random.default_rng(0)
    points = rng.uniform([-0.5, -0.5, 0.3], [0.5, 0.5, 1.5], (5000, 3))
    queries = np.concatenate([points[:40] + rng.normal(0, 0.002, (40, 3)), rng.uniform(-3, 3, (40, 3))])
    expected = cKDTree(points).query(queries)[0]
    assert np.allclose(nearest_distances(queries, points, chunk=1024), expected, rtol=0, atol=1e-9)


def test_kept_grasps_keep_their_rows_and_scores(tmp_path: Path) -> None:
    """``Grasps.select`` and ``Grasps.concatenate`` carry every per-grasp field, the
    ranking's scores included, through a world-frame file."""
    from hug_grasp.io.grasps import Grasps, read_grasps, write_grasps

    rng = np.random.default_rng(0)

    def grasps(n: int, view: str) -> Grasps:
        eye = np.broadcast_to(np.eye(3), (n, 3, 3))
        return Grasps(
            rng.normal(size=(n, 3)),
            eye.copy(),
            np.broadcast_to(np.eye(3), (n, 15, 3, 3)).copy(),
            rng.normal(size=(n, 21, 3)),
            "world",
            object_id=np.array([f"obj{k}" for k in range(n)]),
            view_id=np.array([view] * n),
            score=-rng.random(n),
        )

    a, b = grasps(4, "v0"), grasps(3, "v1")
    best = a.select(np.array([2, 0]))
    assert np.array_equal(best.wrist_position, a.wrist_position[[2, 0]])
    assert list(best.object_id) == ["obj2", "obj0"]
    assert np.array_equal(best.score, a.score[[2, 0]])
    both = Grasps.concatenate([best, b.select(np.arange(1))])
    write_grasps(tmp_path / "g.grasps.npz", both)
    back = read_grasps(tmp_path / "g.grasps.npz")
    assert list(back.view_id) == ["v0", "v0", "v1"]
    assert np.allclose(back.score, np.concatenate([a.score[[2, 0]], b.score[:1]]))


@pytest.mark.parametrize(
    ("changes", "click", "expected"),
    [
        ({"K": None}, "160,120", "missing array 'K'"),
        ({"rgb": np.zeros((H, W, 3), np.float32)}, "160,120", "rgb: expected (H, W, 3) uint8"),
        ({"depth": np.zeros((H, W + 1), np.float32)}, "160,120", "depth: expected shape"),
        ({"depth": (scene_depth() * 1000).astype(np.uint16)}, "160,120", "millimetres"),
        ({"depth": scene_depth() * 1000}, "160,120", "millimetres"),
        ({}, "400,120", "outside the 320x240 image"),
        ({"K": K * [[2], [2], [1]]}, "160,120", "K: principal point (319.0, 239.0) is not near the middle"),
        (
            {"T_world_camera": np.diag([1.0, 1.0, -1.0, 1.0])},
            "160,120",
            "T_world_camera: expected a 4x4 rigid",
        ),
        ({"T_world_camera": np.diag([1000.0, 1000.0, 1000.0, 1.0])}, "160,120", "not scaled or mirrored"),
        ({"T_world_camera": np.full((4, 4), np.nan)}, "160,120", "T_world_camera: expected a 4x4 rigid"),
        ({}, "abc", "error: --click: expected U,V integer pixels, got 'abc'"),
        (
            {"depth": np.where(np.arange(W) < 100, scene_depth(), 0).astype(np.float32)},
            "160,120",
            "no valid depth",
        ),
        (
            {"depth": np.pad(np.full((3, 3), 0.6, np.float32), ((119, H - 122), (159, W - 162)))},
            "160,120",
            "points within",
        ),
    ],
)
def test_bad_frames_fail_in_one_line(tmp_path: Path, checkpoint: Path, changes, click, expected) -> None:
    frame = write_frame(tmp_path / "f.npz", **changes)
    result = run(
        "predict",
        "--rgbd",
        str(frame),
        "--click",
        click,
        "--checkpoint",
        str(checkpoint),
        "-o",
        str(tmp_path / "out"),
    )
    assert result.exit_code == 2, result.output
    assert expected in result.output, result.output
    assert "Traceback" not in result.output
    assert not (tmp_path / "out").exists()
    assert "Usage:" not in result.output  # one line, not click's usage block


@pytest.mark.parametrize("version", ["1", 2, True, None])
def test_a_frame_header_of_another_version_is_named(tmp_path: Path, checkpoint: Path, version) -> None:
    frame = write_frame(tmp_path / "f.npz")
    with np.load(frame) as data:
        arrays = {k: data[k] for k in data.files if k != "header"}
    np.savez(frame, header=np.array(json.dumps({"format": "hug.rgbd_frame", "version": version})), **arrays)
    result = run("predict", "--rgbd", str(frame), "--click", "160,120", "--checkpoint", str(checkpoint))
    assert result.exit_code == 2, result.output
    assert "expected hug.rgbd_frame version 1" in result.output, result.output


def test_bad_checkpoints_fail_in_one_line(tmp_path: Path, checkpoint: Path) -> None:
    frame = str(write_frame(tmp_path / "f.npz"))
    other = tmp_path / "other"
    other.mkdir()
    (other / "config.json").write_text(json.dumps({"format": "hug.dataset", "version": 1}))
    result = run("predict", "--rgbd", frame, "--click", "160,120", "--checkpoint", str(other))
    assert result.exit_code == 2
    assert "expected hug.checkpoint version 1" in result.output
    doc = json.loads((checkpoint / "config.json").read_text())
    newer = {**doc, "model": {**doc["model"], "dropout": 0.1}}  # a field this hug does not compute
    (checkpoint / "config.json").write_text(json.dumps(newer))
    result = run("predict", "--rgbd", frame, "--click", "160,120", "--checkpoint", str(checkpoint))
    assert result.exit_code == 2
    assert "config.json: model: unknown keys dropout" in result.output
    (checkpoint / "config.json").write_text(json.dumps(doc))
    (checkpoint / "hand.npz").write_bytes((checkpoint / "hand.npz").read_bytes() + b"x")  # another hand
    result = run("predict", "--rgbd", frame, "--click", "160,120", "--checkpoint", str(checkpoint))
    assert result.exit_code == 2
    assert "hand.npz: missing or changed" in result.output


def test_a_model_with_a_small_crop_sees_the_table_all_the_same(
    tmp_path: Path, write_hand, tiny_config
) -> None:
    """The support test reads its own 30 cm crop: a model whose 12 cm crop of the box on the
    table holds no table point predicts on the same support, and ranks, as any other."""
    frame = read_rgbd_frame(write_frame(tmp_path / "f.npz"))
    small = replace(tiny_config(), crop_radius_m=0.12, num_points=256)
    support = {}
    for name, cfg in (("small_crop", small), ("default_crop", tiny_config())):
        ckpt, hand = open_checkpoint(write_checkpoint(tmp_path / name, write_hand, cfg))
        predictor = NumpyPredictor.from_checkpoint(ckpt, hand)
        prediction = predict_frame(predictor, frame, (160, 120), samples=4, steps=2, rank=True)
        assert prediction.scores is not None
        assert len(prediction.scores) == 4
        support[name] = prediction.support
    (n_small, d_small), (n_default, d_default) = support["small_crop"], support["default_crop"]
    assert np.allclose(n_small, n_default)
    assert d_small == pytest.approx(d_default)
    assert np.allclose(np.abs(n_small), [0, 0, 1], atol=1e-3)  # the table faces the camera


def test_bench_refuses_another_hand(tmp_path: Path, checkpoint: Path) -> None:
    bench = tmp_path / "bench"
    bench.mkdir()
    doc = {"format": "hug.bench", "version": 1, "hand_checksum": "0" * 64, "objects": [], "views": []}
    (bench / "bench.json").write_text(json.dumps(doc))
    result = run("bench", "--bench", str(bench), "--checkpoint", str(checkpoint), "-o", str(tmp_path / "r"))
    assert result.exit_code == 2
    assert "is not the checkpoint's hand" in result.output


def test_execute_plans_and_runs_safely(tmp_path: Path, checkpoint: Path) -> None:
    """predict -> retarget -> plan -> run: in MuJoCo, and on the xArm + Ability drivers in dry-run
    (--force: an untrained model's grasps need not be reachable)."""
    frame = str(write_frame(tmp_path / "f.npz"))
    base = ["execute", "--rgbd", frame, "--click", "160,120", "--checkpoint", str(checkpoint), "-k", "2"]
    base.append("--force")
    result = run(*base, "--robot", "sim", "--robot-hand", "wuji", "-o", str(tmp_path / "sim"))
    assert result.exit_code == 0, result.output
    doc = json.loads((tmp_path / "sim" / "execution.json").read_text())
    plan = np.load(tmp_path / "sim" / "plan.npz")
    assert doc["completed"]
    assert doc["commands"] == len(plan["t"])
    assert doc["final_palm_error_m"] < 0.02
    assert doc["support_depth_m"] >= 0.0  # the box stands on a table: the grasp was measured against it
    # Simulated on the observed box first: the executed row was tried exactly when any was.
    assert (doc["verified"] is None) == (doc["verified_candidates"] == 0)
    stages = (None, "success", "pregrasp_contact", "closing_collision", "slip", "drop", "unstable")
    assert doc["verified_candidates"] <= 2
    assert doc["verify_stage"] in stages
    # ... and how deep the executed plan reaches into that box, said when past the strict 10 mm:
    # cleared out of it first (--clear, the default), at most 4 mm unless it could not be.
    inside_m = doc["verify_object_penetration_m"]
    simulated = doc["verified"] is not None
    assert (inside_m is not None) == simulated
    assert (doc["cleared_opened"] is not None) == simulated
    if simulated:
        assert inside_m >= 0
    if doc["cleared_left_m"] == 0.0:
        assert inside_m <= 0.004
        assert 0 <= doc["cleared_opened"] <= 1
        assert doc["cleared_back_m"] >= 0
    warned = "mm into the observed object (the strict limit is 10 mm)" in result.output
    assert warned == (inside_m is not None and inside_m > 0.01)
    # --search (16 by default): only when no candidate lifts the box as it is; a move kept is
    # one that lifts it; --search 0 tries none.
    if doc["search_move"] is not None:
        assert 0 < doc["search_move"] < 16
        assert doc["verified"] is True
    result = run(
        *base, "--robot", "sim", "--robot-hand", "wuji", "--search", "0", "-o", str(tmp_path / "as-is")
    )
    as_is = json.loads((tmp_path / "as-is" / "execution.json").read_text())
    assert result.exit_code == 0
    assert as_is["search_move"] is None
    if as_is["verified"] is not False:  # held as it is, or not simulated: nothing to search
        assert doc["search_move"] is None
        assert doc["grasp"] == as_is["grasp"]
    result = run(*base, "--robot", "xarm-ability", "-o", str(tmp_path / "dry"))
    doc = json.loads((tmp_path / "dry" / "execution.json").read_text())
    assert result.exit_code == 0
    assert doc["dry_run"]
    assert doc["completed"]
    result = run(*base, "--robot", "xarm-ability", "--send", "-o", str(tmp_path / "live"))
    assert result.exit_code == 2
    assert "--camera-pose: required to send to a real arm" in result.output
    np.save(tmp_path / "T.npy", np.eye(4))
    result = run(
        *base,
        "--robot",
        "xarm-ability",
        "--send",
        "--camera-pose",
        str(tmp_path / "T.npy"),
        "-o",
        str(tmp_path / "live"),
    )
    assert result.exit_code == 2
    assert "--ip: required to talk to the xArm controller" in result.output
    assert "Traceback" not in result.output


def test_heuristic_baseline_grasps_the_clicked_box(tmp_path: Path, write_hand) -> None:
    """``--method heuristic`` on the box scene: the palm faces the box along the view ray just in
    front of it, a power grasp (the box is 12 cm wide), fingers closed until they touch it, K
    rolls about the ray; a click on the table is refused in one line."""
    from hug_grasp.perception.support import object_points
    from hug_grasp.prediction.frame import view_inputs
    from hug_grasp.prediction.heuristic import HeuristicPredictor

    write_hand(tmp_path / "hand.npz", kinematic=True)
    frame = write_frame(tmp_path / "f.npz")
    result = run(
        "predict",
        "--rgbd",
        str(frame),
        "--click",
        "160,120",
        "--method",
        "heuristic",
        "--mano",
        str(tmp_path / "hand.npz"),
        "-k",
        "8",
        "-o",
        str(tmp_path / "out"),
    )
    assert result.exit_code == 0, result.output
    g = read_grasps(tmp_path / "out" / "grasps.grasps.npz")
    hand = load_canonical_hand(tmp_path / "hand.npz")
    query = np.array([0.5 / 300 * 0.6, 0.5 / 300 * 0.6, 0.6])  # pixel (160, 120) at 0.6 m
    ray = query / np.linalg.norm(query)
    palm_normal = g.wrist_rotation @ hand["palm_axes"][:, 0]  # out of the palmar surface
    assert np.all(palm_normal @ ray > 0.999)  # the palm faces the box along the view ray
    palm = g.wrist_position + np.einsum(
        "kij,j->ki", g.wrist_rotation, hand["palm_origin"] - hand["rest_joints"][0]
    )
    assert np.allclose(palm[:, 2], 0.6 - 0.015 * ray[2], atol=2e-3)  # just in front of the box face
    fingers = g.wrist_rotation @ hand["palm_axes"][:, 2]
    assert np.ptp(np.arctan2(fingers[:, 1], fingers[:, 0])) > np.deg2rad(45)  # K distinct rolls
    assert len({tuple(np.round(w, 4)) for w in g.wrist_rotation.reshape(8, -1)}) == 8
    predictor = HeuristicPredictor(hand)
    inputs = view_inputs(model_view(read_rgbd_frame(frame), (160, 120)), predictor.sample_params, 0)
    obj = object_points(inputs["query"].astype(np.float64), inputs["points"].astype(np.float64), 0)
    assert np.all(np.abs(obj[:, 2] - 0.6) < 0.01)  # the box face, not the table
    table = run(
        "predict",
        "--rgbd",
        str(frame),
        "--click",
        "40,40",
        "--method",
        "heuristic",
        "--mano",
        str(tmp_path / "hand.npz"),
        "-o",
        str(tmp_path / "t"),
    )
    assert table.exit_code == 2
    assert "on the support surface" in table.output
    assert not (tmp_path / "t").exists()
    bad = run(
        "predict", "--rgbd", str(frame), "--click", "160,120", "--method", "oracle", "-o", str(tmp_path / "b")
    )
    assert bad.exit_code == 2
    assert "--method" in bad.output


def test_a_click_on_the_table_is_refused_for_the_model(tmp_path: Path, checkpoint: Path) -> None:
    """The model would grasp whatever is clicked; a click on the support surface is bad input."""
    frame = write_frame(tmp_path / "f.npz")
    out = run(
        "predict",
        "--rgbd",
        str(frame),
        "--click",
        "40,40",
        "--checkpoint",
        str(checkpoint),
        "-k",
        "2",
        "-o",
        str(tmp_path / "t"),
    )
    assert out.exit_code == 2
    assert "on the support surface" in out.output
    assert not (tmp_path / "t").exists()
    ok = run(
        "predict",
        "--rgbd",
        str(frame),
        "--click",
        "160,120",
        "--checkpoint",
        str(checkpoint),
        "-k",
        "2",
        "-o",
        str(tmp_path / "o"),
    )
    assert ok.exit_code == 0, ok.output


def test_draw_summary_known_answer(bench_grasps) -> None:
    """Two draws of one grasp on each of three (view, object) pairs: SR per draw, their mean, and
    the SE over the pairs of each pair's mean over its draws."""
    grasps = bench_grasps(["v0", "v0", "v1"] * 2, ["a", "b", "a"] * 2)
    success = [True, False, False, True, True, False]  # draw 0: 1 of 3, draw 1: 2 of 3
    records = [{"grasp": i, "success": s} for i, s in enumerate(success)]
    summary = draw_summary(grasps, records[::-1], [3, 4])  # records in any order
    assert summary["seeds"] == [3, 4]
    assert summary["views"] == 3
    assert summary["success_rate_pct_per_draw"] == [33.33, 66.67]
    assert summary["success_rate_pct"]["mean"] == pytest.approx(50.0)
    per_pair = np.array([100.0, 50.0, 0.0])  # (v0, a) held twice, (v0, b) once, (v1, a) never
    assert summary["success_rate_pct"]["se_over_views"] == pytest.approx(per_pair.std(ddof=1) / np.sqrt(3))
    assert summary["sd_between_draws_pct"] == pytest.approx(np.std([100 / 3, 200 / 3], ddof=1))


def test_lifters_first_known_answer() -> None:
    """Five ranked samples; ranks 1, 2 and 4 lift the estimate, rank 4 from the shallowest pose
    and ranks 1 and 2 equally deep: 4, then 1 before 2 (rank breaks the tie), then 0 and 3."""
    lifts = np.array([False, True, True, False, True])
    depth_m = np.array([0.0, 0.012, 0.012, 0.001, 0.003])
    assert lifters_first(lifts, depth_m).tolist() == [4, 1, 2, 0, 3]
    assert lifters_first(np.zeros(3, bool), np.zeros(3)).tolist() == [0, 1, 2]  # none: rank order


@pytest.mark.parametrize(
    "name, expected",
    [
        ("banana", "expected cpu, cuda, cuda:N or mps"),
        ("cuda:99", "CUDA"),  # no machine has 100 GPUs: a CPU build, or an index past them
        pytest.param(
            "cuda",
            "built without CUDA",
            marks=pytest.mark.skipif(torch.version.cuda is not None, reason="a CUDA build of torch"),
        ),
        pytest.param(
            "mps",
            "no MPS",
            marks=pytest.mark.skipif(torch.backends.mps.is_available(), reason="an Apple GPU is here"),
        ),
    ],
)
def test_an_unusable_device_is_named(name: str, expected: str) -> None:
    from hug_grasp.errors import InputError
    from hug_grasp.prediction.predictor import torch_device

    with pytest.raises(InputError, match=f"^device {name}: .*{expected}"):
        torch_device(name)
    assert torch_device("cpu") == torch.device("cpu")


def test_predict_on_an_unusable_device_is_one_line(tmp_path: Path, checkpoint: Path) -> None:
    """Before the model is built (the default engine picks NumPy for --device cpu only)."""
    frame = write_frame(tmp_path / "f.npz")
    args = ["predict", "--rgbd", str(frame), "--click", "160,120", "--checkpoint", str(checkpoint)]
    result = run(*args, "--device", "cuda:99", "-o", str(tmp_path / "out"))
    assert result.exit_code == 2, result.output
    assert "--device cuda:99" in result.output, result.output
    assert not (tmp_path / "out").exists()


# The Python API (hug_grasp.load_model, GraspModel.predict) is what hug predict runs: the same
# grasps and files from arrays as the command writes from the frame's file.


def arrays_of(frame: Path) -> dict[str, np.ndarray]:
    with np.load(frame) as data:
        return {k: data[k] for k in ("rgb", "depth", "K", "T_world_camera")}


def test_predict_from_arrays_writes_what_the_command_writes(tmp_path: Path, checkpoint: Path) -> None:
    frame = write_frame(tmp_path / "f.npz")
    args = ["predict", "--rgbd", str(frame), "--click", "160,120", "--checkpoint", str(checkpoint)]
    result = CliRunner().invoke(main, [*args, "-k", "6", "-o", str(tmp_path / "cli")])
    assert result.exit_code == 0, result.output

    model = hug_grasp.load_model(checkpoint)
    a = arrays_of(frame)
    pred = model.predict(
        a["rgb"], a["depth"], a["K"], (160, 120), k=6, T_world_camera=a["T_world_camera"], name="f"
    )
    assert len(pred.grasps) == 6
    assert pred.grasps.frame == "camera"
    # best first
    assert pred.scores is not None
    assert np.all(np.diff(pred.scores) <= 0)
    pred.save(tmp_path / "api")
    for name in ("overlay.png", "view3d.png"):
        assert (tmp_path / "api" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    g_cli, g_api = (read_grasps(tmp_path / d / "grasps.grasps.npz") for d in ("cli", "api"))
    for name in ("wrist_position", "wrist_rotation", "finger_rotations", "landmarks", "score", "view_id"):
        np.testing.assert_array_equal(getattr(g_api, name), getattr(g_cli, name), err_msg=name)
    # the file's header names the clicked object ("box"); arrays carry no names
    assert g_cli.object_id[0] == "box"
    assert g_api.object_id is None
    docs = [json.loads((tmp_path / d / "prediction.json").read_text()) for d in ("cli", "api")]
    for doc in docs:
        doc.pop("timing_s"), doc.pop("object_id")
        doc["frame"] = Path(doc["frame"]).stem
    assert docs[0] == docs[1]
    assert docs[1]["checkpoint"] == str(checkpoint)
    assert docs[1]["checkpoint_origin"] == "--checkpoint"


def test_mano_params_of_a_prediction(tmp_path: Path, checkpoint: Path) -> None:
    a = arrays_of(write_frame(tmp_path / "f.npz"))
    pred = hug_grasp.load_model(checkpoint).predict(a["rgb"], a["depth"], a["K"], (160, 120), k=3)
    params = pred.to_mano_params()
    rest_wrist = np.asarray(pred.hand["rest_joints"])[0]
    np.testing.assert_allclose(params.transl, pred.grasps.wrist_position - rest_wrist)
    assert params.hand_pose.shape == (3, 45)
    assert params.betas.shape == (3, 10)
    np.testing.assert_allclose(params.betas[0], pred.hand["betas"])


def test_bad_arrays_are_named(tmp_path: Path, checkpoint: Path) -> None:
    model = hug_grasp.load_model(checkpoint)
    a = arrays_of(write_frame(tmp_path / "f.npz"))
    with pytest.raises(hug_grasp.InputError, match=r"depth: .*millimetres"):
        model.predict(a["rgb"], a["depth"] * 1000, a["K"], (160, 120))
    with pytest.raises(hug_grasp.InputError, match=r"T_world_camera: expected a 4x4 rigid"):
        model.predict(a["rgb"], a["depth"], a["K"], (160, 120), T_world_camera=np.diag([1.0, 1, -1, 1]))
    with pytest.raises(hug_grasp.InputError, match=r"outside the 320x240 image"):
        model.predict(a["rgb"], a["depth"], a["K"], (400, 120))
    with pytest.raises(hug_grasp.InputError, match="k 0"):
        model.predict(a["rgb"], a["depth"], a["K"], (160, 120), k=0)
    with pytest.raises(hug_grasp.InputError, match="hand: the heuristic needs the canonical hand"):
        hug_grasp.load_model(method="heuristic")
    with pytest.raises(hug_grasp.InputError, match="method 'flow'"):
        hug_grasp.load_model(method="flow")


def test_heuristic_through_the_api(tmp_path: Path, checkpoint: Path) -> None:
    a = arrays_of(write_frame(tmp_path / "f.npz"))
    model = hug_grasp.load_model(method="heuristic", hand=checkpoint / "hand.npz")
    pred = model.predict(a["rgb"], a["depth"], a["K"], (160, 120), k=2)
    assert pred.meta["method"] == "heuristic"
    assert pred.meta["checkpoint"] is None
    assert len(pred.grasps) == 2


def test_the_package_exports_its_readers_lazily() -> None:
    code = (
        "import sys, hug_grasp; light = 'numpy' not in sys.modules and 'torch' not in sys.modules; "
        "[getattr(hug_grasp, n) for n in hug_grasp.__all__]; print(light)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "True", out.stderr
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        hug_grasp.nope  # noqa: B018


def test_the_scene_glb_opens_in_trimesh_where_the_grasps_are(tmp_path: Path, checkpoint: Path) -> None:
    """scene.glb, read by a peer library: the first three hands as whole meshes posed where the
    grasps file puts them, and the observed points, in the frame's world (z up) as glTF's y up."""
    trimesh = pytest.importorskip("trimesh")
    from hug_grasp.hand.posing import HandPosing

    frame = write_frame(tmp_path / "f.npz", T_world_camera=np.array(
        [[1.0, 0, 0, 0.1], [0, -1, 0, 0.2], [0, 0, -1, 0.9], [0, 0, 0, 1]]
    ))  # fmt: skip
    out = tmp_path / "pred"
    result = run("predict", "--rgbd", str(frame), "--click", "160,120", "--checkpoint", str(checkpoint),
                 "-k", "5", "-o", str(out))  # fmt: skip
    assert result.exit_code == 0, result.output
    scene = trimesh.load(out / "scene.glb", force="scene")
    assert sorted(scene.geometry) == ["hand_1_best", "hand_2", "hand_3", "observed_points"]
    grasps = read_grasps(out / "grasps.grasps.npz")
    hand = load_canonical_hand(checkpoint / "hand.npz")
    posed = HandPosing(hand).vertices(grasps.wrist_position, grasps.wrist_rotation, grasps.finger_rotations)
    world = posed @ grasps.T_world_camera[:3, :3].T + grasps.T_world_camera[:3, 3]
    gltf = world[..., [0, 2, 1]] * [1, 1, -1]  # z up -> y up: (x, y, z) -> (x, z, -y)
    for k, name in enumerate(["hand_1_best", "hand_2", "hand_3"]):
        transform, geometry = scene.graph.get(name)
        mesh = scene.geometry[geometry]
        placed = trimesh.transform_points(mesh.vertices, transform)
        assert np.abs(placed - gltf[k]).max() < 1e-5
        assert len(mesh.faces) == len(hand["faces"])
    assert len(scene.geometry["observed_points"].vertices) > 1000


def test_a_glb_item_of_the_wrong_shape_is_named(tmp_path: Path) -> None:
    from hug_grasp.errors import InputError
    from hug_grasp.io.glb import GlbMesh, GlbPoints, write_glb

    with pytest.raises(InputError, match="hand: faces: expected"):
        write_glb(
            tmp_path / "a.glb", [GlbMesh("hand", np.zeros((3, 3)), np.array([[0, 1, 3]]), (1, 1, 1, 1))]
        )
    with pytest.raises(InputError, match="cloud: expected a finite"):
        write_glb(tmp_path / "a.glb", [GlbPoints("cloud", np.full((2, 3), np.nan), np.zeros((2, 3)))])
    assert not (tmp_path / "a.glb").exists()


def test_3d_view_draws_the_hand_meshes_and_a_scale_bar(write_hand, tmp_path: Path) -> None:
    """Given the posed vertices, the view fills the hands' surfaces (far more pixels than a
    skeleton) in the rank colours, and the scale bar is 5 cm at the view's scale."""
    from hug_grasp.drawing.view3d import SCALE_BAR_M, SPAN_M, draw_3d_view
    from hug_grasp.hand.posing import HandPosing

    write_hand(tmp_path / "hand.npz", kinematic=True)
    posing = HandPosing(load_canonical_hand(tmp_path / "hand.npz"))
    depth, rgb = scene_depth(), np.full((240, 320, 3), 90, np.uint8)
    query = np.array([0.0, 0.0, 0.6])
    wrist = np.array([[0.0, -0.08, 0.55], [0.05, -0.07, 0.6]])
    rot, fingers = np.tile(np.eye(3), (2, 1, 1)), np.tile(np.eye(3), (2, 15, 1, 1))
    args = (depth, rgb, K, posing(wrist, rot, fingers), query)
    up = np.array([0.0, -1.0, 0.0])
    skeleton = draw_3d_view(*args, best_first=True, up=up)[:420]
    mesh = draw_3d_view(*args, best_first=True, up=up, vertices=posing.vertices(wrist, rot, fingers),
                        faces=posing.faces)[:420]  # fmt: skip

    def coloured(picture, rgb_colour):
        return (np.abs(picture.astype(int) - np.array(rgb_colour) * 255).max(-1) < 90).sum()

    assert coloured(mesh, (0.24, 0.80, 0.30)) > 5 * coloured(skeleton, (0.24, 0.80, 0.30)) > 0
    assert coloured(mesh, (0.95, 0.55, 0.15)) > 200  # the second hand, orange
    dark = (mesh[420 - 14, :420] < 80).all(-1).nonzero()[0]  # the bar's row in the left view
    bar = np.split(dark, np.flatnonzero(np.diff(dark) > 1) + 1)[0]  # its first run: the bar, not the label
    assert abs((bar.max() - bar.min()) - SCALE_BAR_M * 420 / SPAN_M) <= 3
