"""hug train on the synthetic world's dataset: one process with checkpoint and resume, and DDP
with 2 gloo processes under torchrun. Slow: shares the session's processed world."""

from __future__ import annotations

import csv
import itertools
import json
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch

from hug_grasp.data.normalise import Normaliser
from hug_grasp.data.samples import SampleParams
from hug_grasp.data.stream import GraspStream, StreamParams, collate
from hug_grasp.hand.kinematics import HandKinematics
from hug_grasp.io.canonical_hand import load_canonical_hand
from hug_grasp.io.checkpoint import load_checkpoint
from hug_grasp.io.grasps import read_grasps
from hug_grasp.model.hug_model import HugConfig, HugModel
from hug_grasp.model.pointnext import PointNeXtConfig
from hug_grasp.training.loss import state_landmarks
from hug_grasp.training.trainer import TrainConfig, Trainer

pytestmark = pytest.mark.slow
SMALL = ["--config", "small", "--batch", "2", "--workers", "0", "--warmup", "0", "--lr", "1e-3"]


def losses(run: Path) -> list[float]:
    with open(run / "log.csv", newline="") as f:
        return [float(r["loss"]) for r in csv.DictReader(f)]


def test_train_checkpoint_and_resume(processed, cli, tmp_path: Path) -> None:
    _, dataset = processed
    run = tmp_path / "run"
    cli("hug", "train", "--data", str(dataset), "-o", str(run), "--steps", "3", *SMALL)
    hand = load_canonical_hand(dataset / "hand.npz")
    ckpt = load_checkpoint(run / "last", hand_checksum=hand.checksum)
    assert ckpt.doc["step"] == 3
    assert ckpt.doc["ema"]
    assert ckpt.config.image_encoder == "small"
    cli("hug", "train", "--data", str(dataset), "-o", str(run), "--steps", "5", "--resume", *SMALL)
    assert len(losses(run)) == 5
    assert load_checkpoint(run / "last").doc["step"] == 5
    # Resuming with other targets than the weights were trained on is refused, naming RUN/last.
    for change, says in (
        (["--seed", "1"], "resumed with other training data"),
        (["--config", "rgb_only", "--base", "small"], "resumed with another config"),
    ):
        args = ["hug", "train", "--data", str(dataset), "-o", str(run), "--steps", "6", "--resume", *SMALL]
        refused = cli(*args, *change, check=False)
        assert refused.returncode == 2
        assert says in refused.stderr
        assert "Traceback" not in refused.stderr
    assert load_checkpoint(run / "last").doc["step"] == 5  # untouched
    (tmp_path / "not_a_dataset").mkdir()
    bad = cli("hug", "train", "--data", str(tmp_path / "not_a_dataset"), "-o", str(run), *SMALL, check=False)
    assert bad.returncode == 2
    assert "dataset.json" in bad.stderr
    assert "Traceback" not in bad.stderr


TEN_STEPS = ["--steps", "10", "--save-every", "4", *SMALL]


@pytest.fixture(scope="module")
def reference_run(processed, cli, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Ten steps run through, saved every 4."""
    run = tmp_path_factory.mktemp("reference") / "run"
    cli("hug", "train", "--data", str(processed[1]), *TEN_STEPS, "-o", str(run))
    return run


@pytest.mark.parametrize(
    "sig, cadence, code",
    [
        ("SIGINT", [], 130),
        ("SIGTERM", [], 143),
        ("SIGKILL", [], -9),
        ("SIGKILL", ["--save-every-min", "1e-6"], -9),
    ],
    ids=["ctrl-c", "sigterm", "kill-9", "kill-9-timed-saves"],
)
def test_a_stopped_run_resumes_to_the_same_weights(
    processed, reference_run: Path, cli, interrupt, files_of, tmp_path: Path, sig, cadence, code
) -> None:
    """``hug train`` stopped past its step-4 save, then ``--resume``d: the same log, weights and
    checkpoint as the run that went through. Ctrl-C and SIGTERM save the step they stopped after
    (exit 130 and 143); kill -9 loses what came after the last save: step 4, or a later step
    when saves are also due by time (``--save-every-min``)."""
    _, dataset = processed
    args = ["train", "--data", str(dataset), *TEN_STEPS, *cadence]
    run = tmp_path / "run"
    hug = str(Path(sys.executable).parent / "hug")

    def logged_past_the_save() -> bool:
        log = run / "log.csv"
        return (
            (run / "last" / "trainer_state.json").exists()
            and log.exists()
            and len(log.read_text().splitlines()) > 6
        )

    assert interrupt([hug, *args, "-o", str(run)], logged_past_the_save, sig) == code
    assert not (run / "weights_rank0.sha256").exists()  # stopped before the end
    saved = load_checkpoint(run / "last").doc["step"]
    if sig == "SIGKILL":
        assert saved == 4 if not cadence else saved > 4, saved
    else:  # the step it stopped after, every step of it logged
        assert saved >= 6, (saved, len(losses(run)))
        assert len(losses(run)) == saved, (saved, len(losses(run)))
    cli("hug", *args, "-o", str(run), "--resume")
    reference, resumed = files_of(reference_run), files_of(run)
    assert resumed.keys() == reference.keys()
    assert resumed["log.csv"] == reference["log.csv"]
    assert resumed["weights_rank0.sha256"] == reference["weights_rank0.sha256"]
    assert resumed["last/model.safetensors"] == reference["last/model.safetensors"]
    assert [p.name for p in run.rglob(".*")] == []  # no temporary left behind


def test_a_cached_run_resumes_to_the_same_weights(processed, cli, files_of, tmp_path: Path) -> None:
    """``train.sample_cache`` (the shipped config's): five steps straight through, and three then
    ``--resume`` to five, give the same log and weights; the cache is made anew on resume and
    its epochs replay the same batches."""
    _, dataset = processed
    args = ["--config", "shape_percentiles_gravity_click_groups", "--batch", "4", "--workers", "0"]
    straight, resumed = tmp_path / "straight", tmp_path / "resumed"
    cli("hug", "train", "--data", str(dataset), "-o", str(straight), "--steps", "5", *args)
    cli("hug", "train", "--data", str(dataset), "-o", str(resumed), "--steps", "3", *args)
    cli("hug", "train", "--data", str(dataset), "-o", str(resumed), "--steps", "5", "--resume", *args)
    a, b = files_of(straight), files_of(resumed)
    assert len(losses(straight)) == 5
    assert a["log.csv"] == b["log.csv"]
    assert a["weights_rank0.sha256"] == b["weights_rank0.sha256"]
    assert a["last/model.safetensors"] == b["last/model.safetensors"]
    assert load_checkpoint(straight / "last").doc["train"]["sample_cache"] is True


@pytest.mark.parametrize("sig, code", [("SIGTERM", 143), ("SIGINT", 130)], ids=["scancel", "ctrl-c"])
def test_a_signal_to_the_process_group_saves_the_step(
    processed, interrupt, tmp_path: Path, sig: str, code: int
) -> None:
    """The signal reaches the loader's worker too (a terminal's Ctrl-C, Slurm's scancel): the
    worker leaves it to the main process, which saves the step it stopped after."""
    _, dataset = processed
    run = tmp_path / "run"
    args = ["train", "--data", str(dataset), *TEN_STEPS[:4], *SMALL, "--workers", "1", "-o", str(run)]
    hug = str(Path(sys.executable).parent / "hug")

    def logged_past_the_save() -> bool:
        log = run / "log.csv"
        return (run / "last" / "trainer_state.json").exists() and len(log.read_text().splitlines()) > 6

    assert interrupt([hug, *args], logged_past_the_save, sig, group=True) == code
    saved = load_checkpoint(run / "last").doc["step"]
    assert saved >= 6, (saved, len(losses(run)))
    assert len(losses(run)) == saved, (saved, len(losses(run)))


def test_ddp_two_processes_agree(processed, cli, tmp_path: Path) -> None:
    _, dataset = processed
    assert len(json.loads((dataset / "dataset.json").read_text())["shards"]) >= 2  # one per rank at least
    run = tmp_path / "ddp"
    torchrun = str(Path(sys.executable).parent / "torchrun")
    cli(
        torchrun,
        "--nproc-per-node",
        "2",
        "-m",
        "hug_grasp.train",
        "--data",
        str(dataset),
        "-o",
        str(run),
        "--steps",
        "12",
        *SMALL,
    )
    digests = {p.read_text() for p in run.glob("weights_rank*.sha256")}
    # identical weights
    assert len(list(run.glob("weights_rank*.sha256"))) == 2
    assert len(digests) == 1
    curve = losses(run)
    # the loss falls
    assert len(curve) == 12
    assert sum(curve[-4:]) < sum(curve[:4])


def test_predict_bench_and_validation_on_the_world(processed, world: Path, cli, tmp_path: Path) -> None:
    """Train with --bench (val SR each 3 steps, best checkpoint kept), then hug predict on a
    rendered bench view and hug bench, both through aria2mesh's files."""
    _, dataset = processed
    run = tmp_path / "run"
    cli(
        "hug",
        "train",
        "--data",
        str(dataset),
        "-o",
        str(run),
        "--steps",
        "3",
        *SMALL,
        "--bench",
        str(world / "bench"),
        "--bench-every",
        "3",
        "--bench-samples",
        "1",
    )
    with open(run / "bench.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["step"] for r in rows] == ["3"]
    assert int(rows[0]["grasps"]) > 0
    best = load_checkpoint(run / "best")
    assert best.doc["bench"]["success_rate_pct"] == float(rows[0]["success_rate_pct"])

    bench = json.loads((world / "bench" / "bench.json").read_text())
    view = bench["views"][0]
    name, (u, v) = sorted(view["clicks"].items())[0]
    frame = world / "bench" / view["file"]
    out = tmp_path / "pred"
    cli(
        "hug",
        "predict",
        "--rgbd",
        str(frame),
        "--click",
        f"{u},{v}",
        "--checkpoint",
        str(run / "last"),
        "-k",
        "4",
        "--rank",
        "-o",
        str(out),
    )
    with np.load(frame) as z:
        depth, K = z["depth"], z["K"]
    clicked = depth[v, u] * np.array([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], 1.0])
    grasps = read_grasps(out / "grasps.grasps.npz")
    R = np.concatenate([grasps.wrist_rotation, grasps.finger_rotations.reshape(-1, 3, 3)])
    assert len(grasps) == 4
    assert np.abs(R @ R.transpose(0, 2, 1) - np.eye(3)).max() < 1e-5
    assert (np.linalg.norm(grasps.wrist_position - clicked, axis=1) < 0.3).all()
    assert list(grasps.object_id) == [name] * 4
    assert (out / "overlay.png").stat().st_size > 10_000

    results = tmp_path / "bench"
    done = cli(
        "hug",
        "bench",
        "--bench",
        str(world / "bench"),
        "--checkpoint",
        str(run / "last"),
        "-k",
        "2",
        "--keep",
        "1",
        "--split",
        "all",
        "--draws",
        "2",
        "-o",
        str(results),
    )
    doc = json.loads((results / "results.json").read_text())
    predicted = read_grasps(results / "predicted.grasps.npz")
    assert doc["split"] == "all"
    assert len(doc["grasps"]) == len(predicted)
    clicked = sum(len(view["clicks"]) for view in bench["views"])
    # the best of 2, twice
    assert len(predicted) == 2 * clicked
    assert np.isfinite(predicted.score).all()
    first, second = predicted.select(np.arange(clicked)), predicted.select(np.arange(clicked, 2 * clicked))
    assert list(first.object_id) == list(second.object_id)  # the same clicks in the same order
    assert not np.allclose(first.wrist_position, second.wrist_position)  # other noise
    draws = json.loads((results / "draws.json").read_text())
    sr = doc["aggregates"]["all"]["success_rate_pct"]["mean"]
    assert draws["seeds"] == [0, 1]
    assert np.mean(draws["success_rate_pct_per_draw"]) == pytest.approx(sr, abs=0.01)
    assert done.stdout.startswith("SR ")
    assert "mean of 2 draws" in done.stdout

    # --verify: every ranked sample first runs on the object as its view sees it (an observed
    # benchmark of hull estimates, scored by aria2mesh); the kept one is, of those that hold,
    # the least inside the estimate (the first of equals), else the best-ranked.
    verified = tmp_path / "verified"
    cli("hug", "bench", "--bench", str(world / "bench"), "--checkpoint", str(run / "last"),
        "-k", "2", "--keep", "1", "--split", "all", "--verify", "-o", str(verified))  # fmt: skip
    observed = json.loads((verified / "verify" / "bench" / "bench.json").read_text())
    tried = json.loads((verified / "verify" / "results" / "results.json").read_text())["grasps"]
    samples = read_grasps(verified / "verify" / "samples.grasps.npz")
    kept = read_grasps(verified / "predicted.grasps.npz")
    assert 0 < len(observed["objects"]) <= clicked
    assert len(samples) == 2 * len(observed["objects"])
    assert all(Path(o["asset"]).parent.parent == verified / "verify" / "bench" for o in observed["objects"])
    holds = {r["grasp"]: r["success"] for r in tried}
    depth = {r["grasp"]: r["penetration_depth_m"] or 0.0 for r in tried}
    for estimate in (o["name"] for o in observed["objects"]):
        rows = np.flatnonzero(samples.object_id == estimate)
        lifters = [int(r) for r in rows if holds[int(r)]]
        first = min(lifters, key=lambda r: depth[r]) if lifters else rows[0]  # else the best-ranked
        view = str(samples.view_id[first])
        mine = np.flatnonzero((kept.view_id == view) & (kept.object_id == estimate.split("_", 2)[2]))
        assert len(mine) == 1
        assert np.allclose(kept.wrist_position[mine[0]], samples.wrist_position[first])


def test_overfitting_eight_samples(processed) -> None:
    """The model and loss can memorise: 8 dataset samples, 600 steps (about 2.5 min on 2 CPU
    cores, docs/benchmarks.md), then 50-step sampling lands within 5 mm of the landmarks."""
    _, dataset = processed
    torch.manual_seed(0)
    params = StreamParams(SampleParams(n_points=1024, random_query=False), shuffle_buffer=0)
    samples = list(itertools.islice(GraspStream(dataset, params), 0, None, 3))[:8]
    assert len(samples) == 8
    batch = collate(samples)
    kin = HandKinematics(load_canonical_hand(dataset / "hand.npz"))
    cfg = replace(
        HugConfig.small(),
        small_image_dim=32,
        num_points=1024,
        pointnext=PointNeXtConfig(width=8, nsample=16, decode_to=2),
    )
    steps = 600
    train_cfg = TrainConfig(
        lr=2e-3,
        lr_point_encoder=2e-3,
        warmup=30,
        schedule="cosine",
        steps=steps,
        ema_start=steps + 1,
        flow_samples=8,
    )
    trainer = Trainer(HugModel(cfg), kin, Normaliser.fit(samples), train_cfg)
    for _ in range(steps):
        trainer.step(batch)
    trainer.model.eval()
    z = trainer.model.sample(batch, samples=4, generator=torch.Generator().manual_seed(1))
    predicted = state_landmarks(trainer.normaliser.denormalise(z.reshape(-1, 99)), kin).reshape(8, 4, 21, 3)
    error = (predicted - state_landmarks(batch["target"], kin)[:, None]).norm(dim=-1).mean()
    assert error < 0.005, f"mean landmark error {error * 1000:.1f} mm"
