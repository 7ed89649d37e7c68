"""aria2mano end to end on the --tiny synthetic world: process -> approve -> export, every
stage checked against the world's ground truth (the paper's acceptance figures).

Slow: shares the session's synthetic world (test_synthetic_world.py makes it if first).
"""

from __future__ import annotations

import csv
import json
import shutil
import tarfile
from pathlib import Path

import cv2
import numpy as np
import pytest
import torch

from aria2mano.fitting.mano_fit import ManoFitter
from aria2mano.hand.layer import ManoLayer
from aria2mano.hand.model_file import load_mano
from aria2mano.io.mps import read_hand_tracking
from aria2mano.io.recording import read_recording
from aria2mano.pipeline.hands import hands_at
from aria2mano.pipeline.views import pinhole_view

pytestmark = pytest.mark.slow


def entries(dataset: Path) -> list[dict]:
    out = []
    for shard in sorted((dataset / "shards").glob("*.tar")):
        with tarfile.open(shard) as tar:
            for m in tar.getmembers():
                if m.name.endswith(".json"):
                    out.append(json.loads(tar.extractfile(m).read()))
    return out


def test_grasp_frame_depth_and_masks(processed, world_recordings) -> None:
    work, _ = processed
    for rec_dir, gt, doc in world_recordings:
        rec_work = work / doc["recording"]
        chosen = json.loads((rec_work / "grasp_frame" / "grasp_frame.json").read_text())
        assert abs(chosen["frame_index"] - doc["grasp_frame_index"]) <= 5
        rec = read_recording(rec_dir)
        for label, floor in (("camera-rgb", 0.8), ("slam-front-left", 0.6)):
            view = pinhole_view(rec.cameras[label])
            ious, errors, filled = [], [], []
            for t in view.stream.timestamps_ns:
                truth = view.remap(
                    cv2.imread(str(gt / "labels" / label / f"{t}.png"), cv2.IMREAD_UNCHANGED), nearest=True
                )
                mask = cv2.imread(str(rec_work / "masks" / label / f"{t}.mask.png"), cv2.IMREAD_UNCHANGED) > 0
                if (truth == 1).sum() > 200:  # the object is visible
                    ious.append(((truth == 1) & mask).sum() / ((truth == 1) | mask).sum())
                depth = (
                    cv2.imread(str(rec_work / "depth" / label / f"{t}.depth.png"), cv2.IMREAD_UNCHANGED)
                    / 1000.0
                )
                true_mm = cv2.imread(str(gt / "depth" / label / f"{t}.png"), cv2.IMREAD_UNCHANGED)
                true = view.remap(true_mm.astype(np.float32), nearest=True) / 1000.0
                band = (depth > 0) & (np.abs(true - 0.5) < 0.1)
                errors.append(np.median(np.abs(depth[band] - true[band])))
                conf = cv2.imread(str(rec_work / "depth" / label / f"{t}.conf.png"), cv2.IMREAD_UNCHANGED) > 0
                assert not (conf & (depth == 0)).any()  # conf: measured pixels, a subset of the depth
                filled.append(((depth > 0) & ~conf).sum() / max((depth > 0).sum(), 1))
            assert np.mean(ious) >= floor, (doc["recording"], label, np.mean(ious))
            assert np.median(errors) <= 0.01, (label, np.median(errors))
            assert np.mean(filled) > 0.01  # the hole fill adds pixels that conf does not mark


def test_fit_accuracy(processed, world_recordings) -> None:
    work, _ = processed
    fitter = ManoFitter(ManoLayer(load_mano("right"), dtype=torch.float64, validate=False))
    for rec_dir, gt, doc in world_recordings:
        fit = json.loads((work / doc["recording"] / "mano_fit" / "fit.json").read_text())
        per_frame = np.array([f["fingertip_error_m"] for f in fit["per_frame"]])
        assert per_frame.mean() < 0.006  # single frames under 3 mm landmark noise
        assert fit["grasp"]["fingertip_error_m"] < 0.002  # the hold-averaged grasp
        # Noise-free tracking of the hold: the fit itself is sub-millimetre.
        rec = read_recording(rec_dir)
        lo, hi = doc["hold_frames"]
        t = rec.rgb.timestamps_ns[lo : hi + 1]
        hands = hands_at(t, read_hand_tracking(gt / "hand_tracking_noise_free.csv"), rec.trajectory())
        result = fitter.fit(hands.landmarks[:, 1], valid=hands.valid(1))
        assert result.fingertip_error_m.mean() < 0.001
        assert (result.anatomy_loss == 0).all()


def test_exported_grasps_match_the_truth(processed, world: Path) -> None:
    _, dataset = processed
    found = entries(dataset)
    assert found
    for e in found:
        truth = np.load(world / "_gt" / e["recording"] / "grasp.grasps.npz")
        T_camera_world = np.linalg.inv(np.array(e["T_world_camera"]))
        wrist = T_camera_world[:3, :3] @ truth["wrist_position"][0] + T_camera_world[:3, 3]
        R = T_camera_world[:3, :3] @ truth["wrist_rotation"][0]
        assert np.linalg.norm(np.array(e["grasp"]["wrist_position"]) - wrist) <= 0.005
        dR = np.array(e["grasp"]["wrist_rotation"]) @ R.T
        assert np.degrees(np.arccos(np.clip((np.trace(dR) - 1) / 2, -1, 1))) <= 5.0
        # The entry's K projects the grasp into its 224 image, onto the object's side of it.
        uv = (np.array(e["K"]) @ np.array(e["grasp"]["landmarks"]).T).T
        uv = uv[:, :2] / uv[:, 2:]
        assert ((uv >= 0) & (uv < 224)).all(1).sum() >= 5


def test_recovered_grasps_replay_on_the_bench(processed, world: Path, cli, tmp_path: Path) -> None:
    """``aria2mano grasps`` collects each approved recording's grasp (world frame, the target's
    object id), and ``aria2mesh bench eval`` replays it beside the true grasps of the same
    recordings: the pipeline oracle. The true grasps are verified oracle grasps and all hold."""
    work, _ = processed
    cli("aria2mano", "grasps", str(work), "-o", str(tmp_path / "recovered.grasps.npz"))
    with np.load(tmp_path / "recovered.grasps.npz") as z:
        recovered = {k: z[k] for k in z.files if k != "header"}
        assert json.loads(str(z["header"]))["frame"] == "world"
    truth = {}
    for k, rec_id in enumerate(recovered["view_id"]):
        with np.load(world / "_gt" / rec_id / "grasp.grasps.npz") as z:
            truth[rec_id] = {k: z[k] for k in z.files if k != "header"}
            shutil.copy(world / "_gt" / rec_id / "grasp.grasps.npz", tmp_path / f"true_{k}.grasps.npz")
        gt = json.loads((world / "_gt" / rec_id / "gt.json").read_text())
        assert recovered["object_id"][k] == gt["target"]
        error = np.linalg.norm(recovered["landmarks"][k] - truth[rec_id]["landmarks"][0], axis=-1)
        assert error.mean() <= 0.006, (rec_id, error)
    cli(
        "aria2mesh",
        "bench",
        "eval",
        "--bench",
        str(world / "bench"),
        "--grasps",
        str(tmp_path / "recovered.grasps.npz"),
        "-o",
        str(tmp_path / "recovered"),
    )
    results = json.loads((tmp_path / "recovered" / "results.json").read_text())
    assert len(results["grasps"]) == len(recovered["view_id"])
    for k in range(len(truth)):
        cli(
            "aria2mesh",
            "bench",
            "eval",
            "--bench",
            str(world / "bench"),
            "--grasps",
            str(tmp_path / f"true_{k}.grasps.npz"),
            "-o",
            str(tmp_path / f"true_{k}"),
        )
        true = json.loads((tmp_path / f"true_{k}" / "results.json").read_text())
        assert true["aggregates"]["all"]["success_rate_pct"]["mean"] == 100.0


def test_dataset_layout(processed) -> None:
    _, dataset = processed
    doc = json.loads((dataset / "dataset.json").read_text())
    with open(dataset / "index.csv", newline="") as f:
        index = list(csv.DictReader(f))
    assert doc["format"] == "hug.dataset"
    assert doc["counts"]["entries"] == len(index) > 0
    assert doc["name"] == "hugs"  # export's --name default
    assert [int(r["rank"]) for r in index] == list(range(len(index)))
    sizes = [s["size"] for s in doc["subsets"]]
    assert sizes == sorted(sizes)
    assert doc["subsets"][-1] == {"name": "all", "size": len(index)}
    # Nested video-level subsets: whole recordings, each a prefix of the next in rank order.
    for s in doc["subsets"]:
        inside = {r["recording"] for r in index[: s["size"]]}
        outside = {r["recording"] for r in index[s["size"] :]}
        assert not inside & outside
    for shard in doc["shards"]:
        with tarfile.open(dataset / shard["path"]) as tar:
            names = tar.getnames()
        keys = {n.split(".", 1)[0] for n in names}
        assert len(keys) == shard["entries"]
        for key in keys:  # WebDataset: an entry's members sit together, the key has no dot
            members = [n for n in names if n.split(".", 1)[0] == key]
            kind = "rgb.jpg" if "__camera-rgb__" in key else "gray.png"
            assert sorted(m.split(".", 1)[1] for m in members) == sorted(
                [kind, "depth.png", "mask.png", "json"]
            )
            _, camera, stamp = key.rsplit("__", 2)
            assert stamp.isdigit()
            assert camera in ("camera-rgb", "slam-front-left")
    e = entries(dataset)[0]
    assert e["width"] == e["height"] == 224
    assert e["quality"]["confident_depth_fraction"] >= 0.6
    assert e["frame_index"] >= 20
    assert (dataset / "hand.npz").exists()


def test_rerun_skips_finished_stages(processed, world: Path, cli) -> None:
    work, _ = processed
    before = {p: p.stat().st_mtime_ns for p in work.glob("*/*/status.json")}
    recs = sorted(str(p) for p in (world / "recordings").iterdir())
    cli("aria2mano", "process", *recs, "--work", str(work), "--prompts", str(world / "prompts"))
    assert {p: p.stat().st_mtime_ns for p in work.glob("*/*/status.json")} == before


@pytest.mark.parametrize("sig", ["SIGINT", "SIGKILL"])
def test_a_killed_export_reruns_to_the_same_files(
    processed, interrupt, files_of, cli, tmp_path: Path, sig: str
) -> None:
    """``aria2mano export`` interrupted (Ctrl-C or kill -9) once its first shard is written:
    no dataset.json claims a finished dataset, and the rerun writes exactly the files of the
    uninterrupted export (the session's, same options)."""
    import sys

    work, dataset = processed
    out = tmp_path / "dataset"
    args = [str(Path(sys.executable).parent / "aria2mano"), "export", str(work), "-o", str(out)]
    args += ["--subsets", "20,40", "--shard-size", "10"]
    code = interrupt(args, lambda: any(out.glob("shards/*.tar")), sig)
    assert code != 0
    assert not (out / "dataset.json").exists()
    cli(*args, timeout=600)  # the environment of the session's export (BLAS settings change last bits)
    rerun_files, reference = files_of(out), files_of(dataset)
    assert rerun_files.keys() == reference.keys()
    for name, content in reference.items():
        if name == "dataset.json":  # the same document, but for when it was made
            a, b = json.loads(rerun_files[name]), json.loads(content)
            assert a.pop("created_at") >= b.pop("created_at")
            assert a == b
        else:
            assert rerun_files[name] == content, name
    assert [p.name for p in out.rglob(".*")] == []  # no temporary left behind


def test_bad_recordings_fail_alone(world: Path, cli, tmp_path: Path) -> None:
    recs = sorted((world / "recordings").iterdir())
    broken = tmp_path / "broken"
    shutil.copytree(recs[0], broken)
    (broken / "recording.json").write_text(
        (broken / "recording.json").read_text().replace(recs[0].name, "broken")
    )
    lines = (broken / "slam" / "closed_loop_trajectory.csv").read_text().splitlines()
    lines[10] = lines[10].replace(",", ";", 3)
    (broken / "slam" / "closed_loop_trajectory.csv").write_text("\n".join(lines) + "\n")
    no_prompt = tmp_path / "no_prompt"
    shutil.copytree(recs[1], no_prompt)
    (no_prompt / "recording.json").write_text(
        (no_prompt / "recording.json").read_text().replace(recs[1].name, "no_prompt")
    )
    prompts = tmp_path / "prompts"
    prompts.mkdir()
    work = tmp_path / "work"
    inputs = [str(broken), str(no_prompt), str(tmp_path / "missing")]
    out = cli("aria2mano", "process", *inputs, "--work", str(work), "--prompts", str(prompts), check=False)
    assert out.returncode == 2
    assert "Traceback" not in out.stderr
    assert "closed_loop_trajectory.csv: line 11" in out.stdout
    assert "rejected no_prompt: prompts: no_prompts" in out.stdout
    assert "not an extracted recording" in out.stdout
    status = json.loads((work / "no_prompt" / "prompts" / "status.json").read_text())
    assert status["state"] == "rejected"
    assert status["reason"] == "no_prompts"
    assert (work / "no_prompt" / "depth" / "status.json").exists()  # the stages before it finished


def test_all_rejected_is_not_success(world: Path, cli, tmp_path: Path) -> None:
    """A batch in which nothing could be used says so and exits 1 (rejected, none failed)."""
    rec = sorted((world / "recordings").iterdir())[0]
    (tmp_path / "prompts").mkdir()
    out = cli(
        "aria2mano",
        "process",
        str(rec),
        "--work",
        str(tmp_path / "work"),
        "--prompts",
        str(tmp_path / "prompts"),
        check=False,
    )
    assert out.returncode == 1
    assert "Traceback" not in out.stderr
    assert "warning: 0 of 1 recordings done, 1 rejected" in out.stderr


def test_recordings_with_one_id_do_not_share_a_work_folder(world: Path, cli, tmp_path: Path) -> None:
    """Two recordings that declare the same id (public datasets call every file video.vrs): the
    second fails with both paths named, in one batch or in a later run, and nothing is reused."""
    rec = sorted((world / "recordings").iterdir())[0]
    a, b = tmp_path / "a" / rec.name, tmp_path / "b" / rec.name
    shutil.copytree(rec, a)
    shutil.copytree(rec, b)
    work = tmp_path / "work"
    out = cli(
        "aria2mano",
        "process",
        str(a),
        str(b),
        "--work",
        str(work),
        "--prompts",
        str(world / "prompts"),
        check=False,
    )
    assert out.returncode == 2
    assert f"is also the id of {a}" in out.stdout
    assert json.loads((work / rec.name / "source.json").read_text())["recording"] == str(a.resolve())
    again = cli(
        "aria2mano", "process", str(b), "--work", str(work), "--prompts", str(world / "prompts"), check=False
    )
    assert again.returncode == 2
    assert "is already used in" in again.stdout


def _turn_world(csv_path: Path, Q: np.ndarray) -> None:
    """Re-express a trajectory CSV in another world frame: poses Q T, gravity Q g."""
    from scipy.spatial.transform import Rotation

    with open(csv_path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    col = {name: header.index(name) for name in header}
    for row in body:
        t = np.array([float(row[col[f"t{a}_world_device"]]) for a in "xyz"])
        q = [float(row[col[f"q{a}_world_device"]]) for a in "xyzw"]
        g = np.array([float(row[col[f"gravity_{a}_world"]]) for a in "xyz"])
        R = Q @ Rotation.from_quat(q).as_matrix()
        for a, v in zip("xyz", Q @ t, strict=True):
            row[col[f"t{a}_world_device"]] = repr(float(v))
        for a, v in zip("xyzw", Rotation.from_matrix(R).as_quat(), strict=True):
            row[col[f"q{a}_world_device"]] = repr(float(v))
        for a, v in zip("xyz", Q @ g, strict=True):
            row[col[f"gravity_{a}_world"]] = repr(float(v))
    with open(csv_path, "w", newline="") as f:
        csv.writer(f).writerows([header, *body])


def test_a_world_that_is_not_z_up_works_alike(processed, world: Path, cli, tmp_path: Path) -> None:
    """The same recording with its trajectory in a y-up world (gravity (0, -9.81, 0)) and in an
    arbitrarily turned one: the same masks and the same exported grasps as the z-up original."""
    from scipy.spatial.transform import Rotation

    work0, _ = processed
    rec = sorted((world / "recordings").iterdir())[0]
    turns = {
        "y_up": Rotation.from_euler("x", -90, degrees=True).as_matrix(),
        "turned": Rotation.from_rotvec([0.4, -1.1, 0.7]).as_matrix(),
    }
    for name, Q in turns.items():
        copy = tmp_path / name / rec.name
        shutil.copytree(rec, copy)
        _turn_world(copy / "slam" / "closed_loop_trajectory.csv", Q)
        work = tmp_path / f"work_{name}"
        cli("aria2mano", "process", str(copy), "--work", str(work), "--prompts", str(world / "prompts"))
        cli("aria2mano", "approve", str(work / rec.name))
        cli("aria2mano", "export", str(work), "-o", str(tmp_path / f"ds_{name}"))
        for mask in sorted((work0 / rec.name / "masks").rglob("*.png"))[::7]:
            a = cv2.imread(str(mask), cv2.IMREAD_UNCHANGED) > 0
            b = (
                cv2.imread(
                    str(work / rec.name / "masks" / mask.relative_to(work0 / rec.name / "masks")),
                    cv2.IMREAD_UNCHANGED,
                )
                > 0
            )
            if a.any():
                assert (a & b).sum() / (a | b).sum() >= 0.95, (name, mask.name)
        original = {e["key"]: e for e in entries(processed[1]) if e["recording"] == rec.name}
        turned = {e["key"]: e for e in entries(tmp_path / f"ds_{name}")}
        assert turned
        assert set(turned) <= set(original)
        for key, e in turned.items():
            o = original[key]["grasp"]
            assert np.abs(np.array(e["grasp"]["wrist_position"]) - o["wrist_position"]).max() <= 0.001
            dR = np.array(e["grasp"]["wrist_rotation"]) @ np.array(o["wrist_rotation"]).T
            assert np.degrees(np.arccos(np.clip((np.trace(dR) - 1) / 2, -1, 1))) <= 0.5


def test_a_changed_input_reruns_exactly_the_stages_that_read_it(
    processed, world: Path, cli, tmp_path: Path
) -> None:
    """Stage fingerprints cover the recording's files: an unchanged copy re-runs nothing; new hand
    tracking re-runs grasp_frame and mano_fit only (the stages that read it); a new trajectory
    re-runs depth (its metric stereo check) and, through their upstream, every stage after it."""
    from scipy.spatial.transform import Rotation

    work0, _ = processed
    rec = sorted((world / "recordings").iterdir())[0]
    copy = tmp_path / "rec" / rec.name
    shutil.copytree(rec, copy)  # copy2: frame mtimes kept
    work = tmp_path / "work"
    shutil.copytree(work0 / rec.name, work / rec.name)
    source = work / rec.name / "source.json"
    source.write_text(json.dumps({"id": rec.name, "recording": str(copy.resolve())}))

    def status_times() -> dict[str, int]:
        return {p.parent.name: p.stat().st_mtime_ns for p in (work / rec.name).glob("*/status.json")}

    def process() -> None:
        cli("aria2mano", "process", str(copy), "--work", str(work), "--prompts", str(world / "prompts"))

    from aria2mano.io.mps import read_hand_tracking, write_hand_tracking

    before = status_times()
    process()
    assert status_times() == before
    tracking = copy / "hand_tracking" / "hand_tracking_results.csv"
    hands = read_hand_tracking(tracking)
    hands.landmarks[...] += 0.001  # every landmark 1 mm off
    write_hand_tracking(tracking, hands)
    process()
    after = status_times()
    assert {stage for stage in before if after[stage] != before[stage]} == {"grasp_frame", "mano_fit"}
    before = after
    _turn_world(
        copy / "slam" / "closed_loop_trajectory.csv", Rotation.from_euler("z", 30, degrees=True).as_matrix()
    )
    process()
    after = status_times()
    rerun = {stage for stage in before if after[stage] != before[stage]}
    assert rerun == {"depth", "prompts", "masks", "grasp_frame", "mano_fit"}, rerun


def test_a_recording_without_hand_tracking_gets_depth_and_masks(world: Path, cli, tmp_path: Path) -> None:
    """A Gen 1-style recording with no hand tracking (recording.json "hand_tracking": null, no
    CSV): it validates, depth, prompts and masks run, and the grasp stages reject it with reason
    no_hand_tracking (process exits 1: nothing failed, one rejected)."""
    rec = sorted((world / "recordings").iterdir())[0]
    copy = tmp_path / "rec" / rec.name
    shutil.copytree(rec, copy)
    doc = json.loads((copy / "recording.json").read_text())
    shutil.rmtree(copy / Path(doc.get("hand_tracking", "hand_tracking/x.csv")).parent)
    doc["hand_tracking"] = None
    (copy / "recording.json").write_text(json.dumps(doc))
    assert cli("aria2mano", "validate", str(copy)).returncode == 0
    work = tmp_path / "work"
    out = cli(
        "aria2mano",
        "process",
        str(copy),
        "--work",
        str(work),
        "--prompts",
        str(world / "prompts"),
        check=False,
    )
    assert out.returncode == 1, out.stderr
    assert "Traceback" not in out.stderr, out.stderr
    state = {
        s: json.loads((work / rec.name / s / "status.json").read_text())
        for s in ("depth", "masks", "grasp_frame")
    }
    assert state["depth"]["state"] == state["masks"]["state"] == "done"
    assert any((work / rec.name / "masks").rglob("*.png"))
    assert state["grasp_frame"]["state"] == "rejected"
    assert state["grasp_frame"]["reason"] == "no_hand_tracking"


def test_frames_on_threads_write_the_same_files(processed, world: Path, tmp_path: Path, files_of) -> None:
    """The depth and masks stages of a recording on one thread and on three write the same
    files, byte for byte, and list them in the same order: frames finish out of order on threads
    and nothing they write may depend on it."""
    from aria2mano.pipeline.depth import DepthParams, run_depth
    from aria2mano.pipeline.masks import MaskParams, run_masks
    from aria2mano.pipeline.prompts import load_stage_prompts

    work, _ = processed
    rec = read_recording(sorted((world / "recordings").iterdir())[0])
    prompts = load_stage_prompts(work / rec.id / "prompts")
    files, listed = {}, {}
    for threads in (1, 3):
        out = tmp_path / str(threads)
        depth = run_depth(rec, out / "depth", DepthParams(), threads=threads)
        masks = run_masks(rec, out / "masks", out / "depth", prompts, MaskParams(), threads=threads)
        files[threads] = files_of(out)
        listed[threads] = [p.relative_to(out) for p in depth.outputs + masks.outputs]
    assert len(files[1]) > 20
    assert sum(name.endswith(".mask.png") for name in files[1]) > 5
    assert files[1] == files[3]
    assert listed[1] == listed[3]


def test_prompts_from_a_locator_service(world: Path, cli, tmp_path: Path) -> None:
    """A pointing service over HTTP stands in for the prompts file (here a fake that answers
    with the annotator's click)."""
    import threading
    from http.server import BaseHTTPRequestHandler, HTTPServer

    rec = sorted((world / "recordings").iterdir())[0]
    click = json.loads((world / "prompts" / f"{rec.name}.json").read_text())["points"][0]
    asked = []

    class Fake(BaseHTTPRequestHandler):
        def log_message(self, *args) -> None:
            pass

        def do_POST(self) -> None:
            body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
            asked.append(body)
            labels = cv2.imread(
                str(world / "_gt" / rec.name / "labels" / "camera-rgb" / f"{body['timestamp_ns']}.png"), -1
            )
            v, u = np.argwhere(labels == 1).mean(0)
            out = json.dumps({"points": [{"u": float(u), "v": float(v), "positive": True}]}).encode()
            self.send_response(200)
            self.send_header("Content-Length", str(len(out)))
            self.end_headers()
            self.wfile.write(out)

    server = HTTPServer(("127.0.0.1", 0), Fake)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        work = tmp_path / "work"
        url = f"http://127.0.0.1:{server.server_address[1]}/point"
        cli("aria2mano", "process", str(rec), "--work", str(work), "--locator-url", url)
    finally:
        server.shutdown()
    assert len(asked) == 1
    assert asked[0]["camera"] == "camera-rgb"
    assert asked[0]["image_jpeg_base64"]
    prompts = json.loads((work / rec.name / "prompts" / "prompts.json").read_text())
    assert prompts["source"] == "locator"
    assert click["camera"] == prompts["points"][0]["camera"]
    assert json.loads((work / rec.name / "mano_fit" / "status.json").read_text())["state"] == "done"


def test_a_processed_frame_is_what_hug_predict_reads(
    processed, world_recordings, cli, tmp_path: Path
) -> None:
    """aria2mano frame: the prompted RGB frame as hug.rgbd_frame; read back through hug's own
    reader (the packages share the file, not code), depth in metres against the truth, and the
    prompt's click on the object in the undistorted view (pinhole and Fisheye624 recordings)."""
    from hug_grasp.io.rgbd_frame import check_click, read_rgbd_frame

    work, _ = processed
    models = set()
    for rec_dir, gt, doc in world_recordings:
        out = tmp_path / f"{doc['recording']}.npz"
        cli("aria2mano", "frame", str(work / doc["recording"]), "-o", str(out))
        frame = read_rgbd_frame(out)
        ((name, click),) = frame.clicks.items()
        assert name == doc["target"]
        check_click(frame, click)  # on the image and on valid depth
        recording = read_recording(rec_dir)
        models.add(recording.cameras["camera-rgb"].camera.model)
        view = pinhole_view(recording.cameras["camera-rgb"])
        t = json.loads(str(np.load(out)["header"]))["timestamp_ns"]
        raw_depth = cv2.imread(str(gt / "depth" / "camera-rgb" / f"{t}.png"), cv2.IMREAD_UNCHANGED)
        true = view.remap(raw_depth.astype(np.float32), nearest=True) / 1000.0
        valid = (frame.depth > 0) & (true > 0)
        assert np.median(np.abs(frame.depth[valid] - true[valid])) < 0.01
        assert np.allclose(frame.K, view.K)
        labels = view.remap(
            cv2.imread(str(gt / "labels" / "camera-rgb" / f"{t}.png"), cv2.IMREAD_UNCHANGED), nearest=True
        )
        assert frame.rgb.shape == (view.height, view.width, 3)
        assert labels[click[1], click[0]] == 1, (doc["recording"], click)  # on the object
    assert models == {"pinhole", "fisheye624"}
    bad = cli(
        "aria2mano",
        "frame",
        str(work / world_recordings[0][2]["recording"]),
        "--index",
        "100000",
        "-o",
        str(out),
        check=False,
    )
    assert bad.returncode == 2
    assert "--index 100000" in bad.stderr
