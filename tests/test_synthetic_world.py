"""The --tiny synthetic world end to end: generated through the packages' CLIs, then checked
against its own ground truth (docs/formats.md §4a).

Slow: builds a 10-object bench and renders two short recordings (about 2-3 min on 2 cores).
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from aria2mano.depth.stereo import rectify, stereo_depth
from aria2mano.io.mps import read_hand_tracking
from aria2mano.io.recording import read_recording

pytestmark = pytest.mark.slow


def test_layout_and_validator(world: Path, world_recordings: list, cli) -> None:
    doc = json.loads((world / "world.json").read_text())
    assert doc["preset"] == "tiny"
    assert len(doc["recordings"]) == 2
    bench = json.loads((world / "bench" / "bench.json").read_text())
    assert len(bench["objects"]) == 10
    assert {o["category"] for o in bench["objects"]} >= {
        "cylindrical",
        "prismatic",
    }
    models = set()
    for rec_dir, _gt, _doc in world_recordings:
        rec = read_recording(rec_dir)
        models.add(rec.rgb.camera.model)
        assert {s.kind for s in rec.cameras.values()} == {"rgb", "gray"}
        assert rec.stereo_pairs
        assert not (rec_dir / "_gt").exists()
        assert "ground_truth" not in {p.name for p in rec_dir.iterdir()}
    assert models == {"pinhole", "fisheye624"}
    out = cli("aria2mano", "validate", *[str(r) for r, _, _ in world_recordings])
    assert out.stdout.count("ok ") == 2


def test_oracle_success_rate(world: Path, world_recordings: list, cli) -> None:
    agg = json.loads((world / "oracle" / "results.json").read_text())["aggregates"]["all"]
    assert agg["success_rate_pct"]["mean"] >= 85.0
    assert agg["objects"] == 10


def test_hand_tracking_matches_the_rendered_hand(world: Path, world_recordings: list, cli) -> None:
    for rec_dir, gt, doc in world_recordings:
        rec = read_recording(rec_dir)
        truth = read_hand_tracking(gt / "hand_tracking_noise_free.csv")
        noisy = rec.hand_tracking()
        assert (noisy.confidence[:, 0] < 0).all()  # the left hand never appears
        first = doc["hand_present_frames"][0]
        assert not truth.tracked("right")[:first].any()
        on_hand = on_any = total = 0
        for label, stream in rec.cameras.items():
            cam = stream.camera
            for k in np.flatnonzero(truth.tracked("right")):
                labels = cv2.imread(
                    str(gt / "labels" / label / f"{stream.timestamps_ns[k]}.png"), cv2.IMREAD_UNCHANGED
                )
                p = (truth.landmarks[k, 1] - cam.T_device_camera[:3, 3]) @ cam.T_device_camera[:3, :3]
                uv, front = cam.project(p)
                inside = front & cam.in_image(uv)
                near = cv2.dilate((labels == 2).astype(np.uint8), np.ones((5, 5), np.uint8))
                uvi = np.round(uv[inside]).astype(int).clip(0, [cam.width - 1, cam.height - 1])
                on_hand += int(near[uvi[:, 1], uvi[:, 0]].sum())
                on_any += int(
                    ((labels == 1) | (near > 0))[uvi[:, 1], uvi[:, 0]].sum()
                )  # the object may occlude
                total += len(uvi)
            before = [
                cv2.imread(str(gt / "labels" / label / f"{t}.png"), cv2.IMREAD_UNCHANGED)
                for t in stream.timestamps_ns[:first:7]
            ]
            assert all(not (b == 2).any() for b in before)  # no hand while looking around
        assert total > 100, (on_hand, on_any, total)
        assert on_hand / total > 0.8, (on_hand, on_any, total)
        assert on_any / total > 0.95, (on_hand, on_any, total)
        # Tracking noise is realistic but bounded; dropouts remove some tracked frames.
        both = noisy.tracked("right") & truth.tracked("right")
        err = np.linalg.norm(noisy.landmarks[both, 1] - truth.landmarks[both, 1], axis=-1)
        assert 0.002 < np.sqrt((err**2).mean()) < 0.012
        assert noisy.tracked("right").sum() == doc["observed_frames"] <= doc["tracked_frames"]
        assert truth.tracked("right").sum() == doc["tracked_frames"]


def test_stereo_depth_matches_ground_truth(world: Path, world_recordings: list, cli) -> None:
    for rec_dir, gt, doc in world_recordings:
        rec = read_recording(rec_dir)
        left, right = rec.cameras["slam-front-left"], rec.cameras["slam-front-right"]
        pair = rectify(left.camera, right.camera)
        u, v = np.meshgrid(np.arange(pair.width), np.arange(pair.height))
        rays = np.stack([u, v, np.ones_like(u)], -1) @ np.linalg.inv(pair.K).T
        to_left = (rays @ pair.R_left.T)[..., 2] / rays[..., 2]
        for k in (5, doc["grasp_frame_index"]):
            depth, ok = stereo_depth(pair, left.image(k), right.image(k))
            gt_mm = cv2.imread(
                str(gt / "depth" / left.label / f"{left.timestamps_ns[k]}.png"), cv2.IMREAD_UNCHANGED
            )
            truth = pair.remap(gt_mm.astype(np.float32) / 1000.0, "left", nearest=True) / to_left
            # True disparity from the ground truth reproduces its depth exactly: f B / (f B / Z).
            disparity = pair.K[0, 0] * pair.baseline_m / np.where(truth > 0, truth, np.inf)
            assert np.allclose(pair.K[0, 0] * pair.baseline_m / disparity[truth > 0], truth[truth > 0])
            band = ok & (np.abs(truth - 0.5) < 0.1)
            assert band.sum() > 2000
            assert np.median(np.abs(depth[band] - truth[band])) < 0.01


def test_ground_truth_grasp_passes_the_protocol(
    world: Path, tmp_path: Path, world_recordings: list, cli
) -> None:
    for _rec, gt, doc in world_recordings:
        out = tmp_path / doc["recording"]
        grasps = str(gt / "grasp.grasps.npz")
        cli("aria2mesh", "bench", "eval", "--bench", str(world / "bench"), "--grasps", grasps, "-o", str(out))
        agg = json.loads((out / "results.json").read_text())["aggregates"]["all"]
        assert agg["grasps"] == 1
        assert agg["success_rate_pct"]["mean"] == 100.0


def test_bad_recordings_fail_alone(world: Path, tmp_path: Path, world_recordings: list, cli) -> None:
    good = world_recordings[0][0]
    no_cal = tmp_path / "no_cal"
    shutil.copytree(good, no_cal)
    (no_cal / "calibration" / "camera-rgb.json").unlink()
    bad_csv = tmp_path / "bad_csv"
    shutil.copytree(good, bad_csv)
    csv = bad_csv / "hand_tracking" / "hand_tracking_results.csv"
    lines = csv.read_text().splitlines()
    lines[5] = lines[5][:40]
    csv.write_text("\n".join(lines) + "\n")
    out = cli("aria2mano", "validate", str(good), str(no_cal), str(bad_csv), check=False)
    assert out.returncode == 2
    assert "Traceback" not in out.stderr
    assert f"ok   {good}" in out.stdout
    assert "camera-rgb.json: missing calibration" in out.stderr
    assert "hand_tracking_results.csv: line 6: expected 155 numeric fields" in out.stderr


def test_recordings_are_reproducible(
    world: Path, tmp_path: Path, world_recordings: list, cli, generator: Path
) -> None:
    """Rendering one recording again with the same seed gives the same files."""
    rec_dir, gt, _doc = world_recordings[0]
    script = (
        "import sys, json; from pathlib import Path; sys.path.insert(0, sys.argv[1]);"
        "from recording import make_recording, RecordingConfig;"
        "d = json.loads(Path(sys.argv[2]).read_text()); out = Path(sys.argv[4]);"
        "make_recording(Path(sys.argv[3]), d['scene'], d['target'], out / 'r', out / 'g',"
        " RecordingConfig.from_json(d['config']))"
    )
    cli(
        sys.executable,
        "-c",
        script,
        str(generator.parent),
        str(gt / "gt.json"),
        str(world / "bench"),
        str(tmp_path),
    )
    again = tmp_path / "r" / rec_dir.name
    for rel in (
        "hand_tracking/hand_tracking_results.csv",
        "slam/closed_loop_trajectory.csv",
        "recording.json",
    ):
        assert (again / rel).read_bytes() == (rec_dir / rel).read_bytes(), rel
    first = sorted((rec_dir / "cameras" / "camera-rgb").iterdir())[-1].name
    assert (again / "cameras" / "camera-rgb" / first).read_bytes() == (
        rec_dir / "cameras" / "camera-rgb" / first
    ).read_bytes()


def _object_pixels(rgb: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """The object's pixels away from its outline (edges mix in the background), as floats."""
    inner = cv2.erode(mask.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    return rgb[inner].astype(float)


def test_bench_views_and_recordings_draw_objects_alike(world: Path, world_recordings: list) -> None:
    """A model trained on recordings is scored on benchmark views: the same object must look the
    same in both (its colour and dot texture, under lights from the same ranges), and neither
    may show it on black."""
    bench = json.loads((world / "bench" / "bench.json").read_text())
    for _rec_dir, gt, doc in world_recordings:
        target = doc["target"]
        scene_objects = [o["name"] for o in bench["objects"] if o["scene"] == doc["scene"]]
        label = scene_objects.index(target) + 1
        in_bench = []
        for view in (v for v in bench["views"] if v["scene"] == doc["scene"]):
            with np.load(world / "bench" / view["file"]) as z:
                in_bench.append(_object_pixels(z["rgb"], z["labels"] == label))
                assert (z["rgb"].sum(-1) < 30).mean() < 0.01  # no black background
        in_recording = []
        for png in sorted((gt / "labels" / "camera-rgb").glob("*.png"))[: doc["hand_present_frames"][0]]:
            mask = cv2.imread(str(png), cv2.IMREAD_UNCHANGED) == 1
            if mask.sum() >= 100:
                frame = world / "recordings" / doc["recording"] / "cameras" / "camera-rgb" / f"{png.stem}.jpg"
                in_recording.append(_object_pixels(cv2.imread(str(frame))[..., ::-1], mask))
        a, b = np.concatenate(in_bench), np.concatenate(in_recording)
        assert len(a) >= 100, target
        assert len(b) >= 100, target
        # Mean colour within 12 % of full scale per channel; contrast (dots) alike.
        assert np.abs(a.mean(0) - b.mean(0)).max() < 30, (target, a.mean(0), b.mean(0))
        assert 0.6 < a.std(0).mean() / b.std(0).mean() < 1.6, (target, a.std(0), b.std(0))
