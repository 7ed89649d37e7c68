"""hug train on the synthetic world's dataset: one process with checkpoint and resume, and DDP
with 2 gloo processes under torchrun. Slow: shares the session's processed world."""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

import pytest

from hug.io.canonical_hand import load_canonical_hand
from hug.io.checkpoint import load_checkpoint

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
    assert ckpt.doc["step"] == 3 and ckpt.doc["ema"] and ckpt.config.image_encoder == "small"
    cli("hug", "train", "--data", str(dataset), "-o", str(run), "--steps", "5", "--resume", *SMALL)
    assert len(losses(run)) == 5 and load_checkpoint(run / "last").doc["step"] == 5
    bad = cli("hug", "train", "--data", str(tmp_path), "-o", str(run), *SMALL, check=False)
    assert bad.returncode == 2 and "dataset.json" in bad.stderr and "Traceback" not in bad.stderr


def test_ddp_two_processes_agree(processed, cli, tmp_path: Path) -> None:
    _, dataset = processed
    assert len(json.loads((dataset / "dataset.json").read_text())["shards"]) >= 2  # one per rank at least
    run = tmp_path / "ddp"
    torchrun = str(Path(sys.executable).parent / "torchrun")
    cli(torchrun, "--nproc-per-node", "2", "-m", "hug.train", "--data", str(dataset), "-o", str(run),
        "--steps", "12", *SMALL)  # fmt: skip
    digests = {p.read_text() for p in run.glob("weights_rank*.sha256")}
    assert len(list(run.glob("weights_rank*.sha256"))) == 2 and len(digests) == 1  # identical weights
    curve = losses(run)
    assert len(curve) == 12 and sum(curve[-4:]) < sum(curve[:4])  # the loss falls
