"""The README's headline command, timed: the shipped model on the shipped frame.

- ``hug predict --rgbd examples/frame.npz --click 112,98 -o OUT``, whole, in a fresh process
  (import, loading the shipped checkpoint, prediction at its default K = 16, writing the grasps,
  the overlay and the 3-D view): wall time, median of ``--repeats``;
- ``python -c "import torch"`` in a fresh process, median of ``--repeats``: the floor of any
  command that runs a torch model;
- inside one process: ``predict_frame`` of the shipped model at K = 1 and K = 16, and of the
  heuristic baseline on the same frame and click (the baseline of the same run).

    python packages/hug/benchmarks/bench_shipped.py [--frame examples/frame.npz] [--out out/benchmarks]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import torch

from hug_grasp.inference.heuristic import HeuristicPredictor
from hug_grasp.inference.predictor import Predictor, predict_frame
from hug_grasp.io.canonical_hand import load_canonical_hand
from hug_grasp.io.rgbd_frame import read_rgbd_frame
from hug_grasp.weights import shipped_checkpoint

CLICK = (112, 98)
HUG = str(Path(sys.executable).parent / "hug")  # the console script next to this interpreter


def median_seconds(fn, repeats: int) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def command_seconds(frame: Path, repeats: int) -> float:
    """Wall time of the headline command in a fresh interpreter, median of ``repeats``."""
    times = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(repeats):
            argv = ["--rgbd", str(frame), "--click", f"{CLICK[0]},{CLICK[1]}", "-o", f"{tmp}/{k}"]
            start = time.perf_counter()
            subprocess.run([HUG, "predict", *argv], check=True, capture_output=True)
            times.append(time.perf_counter() - start)
    return statistics.median(times)


def import_torch_seconds(repeats: int) -> float:
    """Wall time of importing torch alone in a fresh interpreter, median of ``repeats``."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", "import torch"], check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frame", type=Path, default=Path("examples/frame.npz"))
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--out", type=Path, default=Path("out/benchmarks"))
    args = parser.parse_args()
    folder = shipped_checkpoint()
    if folder is None:
        sys.exit("bench_shipped: this build ships no model (hug_grasp/weights/hug_small)")
    frame = read_rgbd_frame(args.frame)
    model = Predictor.from_checkpoint(folder)
    heuristic = HeuristicPredictor(load_canonical_hand(folder / "hand.npz"))
    inside = {
        "model_k1": median_seconds(lambda: predict_frame(model, frame, CLICK, samples=1), args.repeats),
        "model_k16": median_seconds(lambda: predict_frame(model, frame, CLICK, samples=16), args.repeats),
        "heuristic_k16": median_seconds(
            lambda: predict_frame(heuristic, frame, CLICK, samples=16), args.repeats
        ),
    }
    command = command_seconds(args.frame, args.repeats)
    torch_import = import_torch_seconds(args.repeats)
    where = f"{platform.machine()}, {os.cpu_count()} cores"
    size_mb = (folder / "model.safetensors").stat().st_size / 1e6
    lines = [
        f"the shipped model ({size_mb:.1f} MB) on {args.frame}, {where} "
        f"(torch {torch.__version__}, {torch.get_num_threads()} threads)",
        "",
        "| measurement | seconds |",
        "|---|---:|",
        f"| `hug predict --rgbd {args.frame} --click 112,98`, fresh process, K = 16 | {command:.2f} |",
        f'| `python -c "import torch"`, fresh process | {torch_import:.2f} |',
        f"| predict_frame, shipped model, K = 1 | {inside['model_k1']:.3f} |",
        f"| predict_frame, shipped model, K = 16 | {inside['model_k16']:.3f} |",
        f"| predict_frame, heuristic, K = 16 (baseline) | {inside['heuristic_k16']:.3f} |",
        "",
        f"model / heuristic at K = 16: {inside['model_k16'] / inside['heuristic_k16']:.1f}x; "
        f"headline command target <= 2 s: {'met' if command <= 2 else 'missed'}",
    ]
    args.out.mkdir(parents=True, exist_ok=True)
    doc = {
        "machine": where,
        "model_mb": size_mb,
        "command_s": command,
        "import_torch_s": torch_import,
        "predict_s": inside,
    }
    (args.out / "shipped.json").write_text(json.dumps(doc, indent=2) + "\n")
    (args.out / "shipped.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
