"""The README's headline command, timed: the shipped model on the shipped frame.

- ``hug predict --rgbd examples/frame.npz --click 112,98 -o OUT``, whole, in a fresh process
  (import, loading the shipped checkpoint, prediction at its default K = 16, writing the grasps,
  the overlay and the 3-D view): wall time, median of ``--repeats``, on its default engine
  (NumPy) and with ``--engine torch`` (the baseline: the command before the NumPy engine);
- the same with ``--verify`` (baking the simulation hand, every sample simulated on the observed
  object by ``aria2mesh bench eval``), median of up to 3 repeats;
- ``python -c "import torch"`` in a fresh process, median of ``--repeats``: the floor of any
  command that runs a torch model;
- inside one process: ``predict_frame`` of the shipped model at K = 1 and K = 16 on both
  engines, and of the heuristic baseline on the same frame and click;
- writing the outputs (``save_prediction``) of one K = 16 prediction: with the hand (the
  pictures' hand meshes and scene.glb, as ``hug predict`` writes them) against without it
  (skeleton pictures, no .glb: the baseline).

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

from hug_grasp.io.canonical_hand import load_canonical_hand
from hug_grasp.io.rgbd_frame import read_rgbd_frame
from hug_grasp.prediction.frame import predict_frame
from hug_grasp.prediction.heuristic import HeuristicPredictor
from hug_grasp.prediction.loading import load_predictor
from hug_grasp.prediction.outputs import save_prediction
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


def command_seconds(frame: Path, repeats: int, *extra: str) -> float:
    """Wall time of the headline command (with ``extra`` flags) in a fresh interpreter, median of
    ``repeats``."""
    times = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(repeats):
            argv = ["--rgbd", str(frame), "--click", f"{CLICK[0]},{CLICK[1]}", "-o", f"{tmp}/{k}", *extra]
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
    predictors = {
        "numpy": load_predictor(folder, engine="numpy"),
        "torch": load_predictor(folder, engine="torch"),
        "heuristic": HeuristicPredictor(load_canonical_hand(folder / "hand.npz")),
    }
    inside = {
        f"{name}_k{k}": median_seconds(
            lambda p=p, k=k: predict_frame(p, frame, CLICK, samples=k), args.repeats
        )
        for name, p in predictors.items()
        for k in ((16,) if name == "heuristic" else (1, 16))
    }
    hand = load_canonical_hand(folder / "hand.npz")
    prediction = predict_frame(predictors["numpy"], frame, CLICK, samples=16, rank=True)
    with tempfile.TemporaryDirectory() as tmp:
        meta = {"method": "model"}
        writing = {
            "with_meshes": median_seconds(
                lambda: save_prediction(Path(tmp) / "a", prediction, frame, meta, hand=hand), args.repeats
            ),
            "without": median_seconds(
                lambda: save_prediction(Path(tmp) / "b", prediction, frame, meta), args.repeats
            ),
        }
    command = command_seconds(args.frame, args.repeats)
    command_torch = command_seconds(args.frame, args.repeats, "--engine", "torch")
    command_verify = command_seconds(args.frame, min(args.repeats, 3), "--verify")
    torch_import = import_torch_seconds(args.repeats)
    where = f"{platform.machine()}, {os.cpu_count()} cores"
    size_mb = (folder / "model.safetensors").stat().st_size / 1e6
    lines = [
        f"the shipped model ({size_mb:.1f} MB) on {args.frame}, {where} "
        f"(torch {torch.__version__}, {torch.get_num_threads()} threads)",
        "",
        "| measurement | seconds |",
        "|---|---:|",
        f"| `hug predict --rgbd {args.frame} --click 112,98`, fresh process, K = 16 (NumPy engine) "
        f"| {command:.2f} |",
        f"| the same with `--engine torch` (baseline) | {command_torch:.2f} |",
        f"| the same with `--verify` (16 samples simulated on the observed object) | {command_verify:.2f} |",
        f'| `python -c "import torch"`, fresh process | {torch_import:.2f} |',
        f"| predict_frame, shipped model, NumPy engine, K = 1 | {inside['numpy_k1']:.3f} |",
        f"| predict_frame, shipped model, NumPy engine, K = 16 | {inside['numpy_k16']:.3f} |",
        f"| predict_frame, shipped model, torch engine, K = 1 | {inside['torch_k1']:.3f} |",
        f"| predict_frame, shipped model, torch engine, K = 16 | {inside['torch_k16']:.3f} |",
        f"| predict_frame, heuristic, K = 16 | {inside['heuristic_k16']:.3f} |",
        f"| writing the outputs with the hand meshes and scene.glb | {writing['with_meshes']:.3f} |",
        f"| writing them with skeletons only, no .glb (baseline) | {writing['without']:.3f} |",
        "",
        f"headline command, torch engine / NumPy engine: {command_torch / command:.1f}x; "
        f"target <= 2 s: {'met' if command <= 2 else 'missed'}; "
        f"--verify / plain: {command_verify / command:.1f}x; "
        f"outputs with meshes / without: {writing['with_meshes'] / writing['without']:.1f}x",
    ]
    args.out.mkdir(parents=True, exist_ok=True)
    doc = {
        "machine": where,
        "model_mb": size_mb,
        "command_s": command,
        "command_torch_engine_s": command_torch,
        "command_verify_s": command_verify,
        "import_torch_s": torch_import,
        "predict_s": inside,
        "write_outputs_s": writing,
    }
    (args.out / "shipped.json").write_text(json.dumps(doc, indent=2) + "\n")
    (args.out / "shipped.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
