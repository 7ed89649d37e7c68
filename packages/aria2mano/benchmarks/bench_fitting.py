"""MANO fitting speed: one batched fit of many frames against the paper's per-frame loop.

Both fit the same landmark sequence (hands posed by the layer itself with random anatomical
angles inside the prior's limits, optionally with Gaussian noise) with the same optimiser
settings; the per-frame loop warm-starts each frame from the previous one (budget 20), the
batched fit starts cold (budget 50). Reported: frames per second, the speed ratio measured in
the same run, and the mean fingertip error of each (equal accuracy is part of the claim).

    python packages/aria2mano/benchmarks/bench_fitting.py [--frames 128] [--noise-mm 0]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np
import torch

from aria2mano.fitting.mano_fit import ManoFitter
from aria2mano.hand.anatomy import limit_tensors
from aria2mano.hand.layer import ManoLayer
from aria2mano.hand.model_file import load_mano


def sequence(fitter: ManoFitter, frames: int, noise_m: float, seed: int = 0) -> np.ndarray:
    """A smooth random grasping sequence: (frames, 21, 3) landmarks, metres."""
    rng = np.random.default_rng(seed)
    lower, upper = (t.numpy() for t in limit_tensors(torch.float64, torch.device("cpu")))
    a, b = rng.uniform(lower, upper), rng.uniform(lower, upper)
    s = 0.5 - 0.5 * np.cos(np.linspace(0, np.pi, frames))[:, None, None]
    euler = torch.as_tensor(a + s * (b - a))
    root = torch.as_tensor(np.tile(np.eye(3), (frames, 1, 1)))
    with torch.no_grad():
        out = fitter.layer(None, root, fitter.rotations(euler)).landmarks.numpy()
    return out + rng.normal(0, noise_m, out.shape)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=128)
    parser.add_argument("--noise-mm", type=float, default=0.0)
    parser.add_argument("--out", type=Path, default=Path("out/benchmarks"))
    args = parser.parse_args()
    torch.set_num_threads(os.cpu_count() or 1)
    fitter = ManoFitter(ManoLayer(load_mano("right"), dtype=torch.float64, validate=False))
    lms = sequence(fitter, args.frames, args.noise_mm / 1000)
    t0 = time.perf_counter()
    batched = fitter.fit(lms)
    t_batched = time.perf_counter() - t0
    t0 = time.perf_counter()
    per_frame = fitter.fit_sequential(lms)
    t_seq = time.perf_counter() - t0
    seq_err = np.array([r.fingertip_error_m[0] for r in per_frame])
    rows = [
        {
            "method": "per-frame L-BFGS (paper)",
            "seconds": t_seq,
            "frames_per_s": args.frames / t_seq,
            "fingertip_error_mm": float(seq_err.mean() * 1000),
        },
        {
            "method": "batched, one call",
            "seconds": t_batched,
            "frames_per_s": args.frames / t_batched,
            "fingertip_error_mm": float(batched.fingertip_error_m.mean() * 1000),
        },
    ]
    machine = f"{platform.machine()}, {os.cpu_count()} cores, torch {torch.__version__}"
    lines = [
        f"{args.frames} frames, noise {args.noise_mm} mm, {machine}",
        "",
        "| method | s | frames/s | fingertip error (mm) |",
        "|---|---:|---:|---:|",
        *(
            f"| {r['method']} | {r['seconds']:.2f} | {r['frames_per_s']:.0f} "
            f"| {r['fingertip_error_mm']:.2f} |"
            for r in rows
        ),
        "",
        f"batched / per-frame speed: {t_seq / t_batched:.1f}x",
    ]
    args.out.mkdir(parents=True, exist_ok=True)
    result = {
        "machine": machine,
        "frames": args.frames,
        "noise_mm": args.noise_mm,
        "rows": rows,
        "speedup": t_seq / t_batched,
    }
    (args.out / "mano_fitting.json").write_text(json.dumps(result, indent=2) + "\n")
    (args.out / "mano_fitting.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
