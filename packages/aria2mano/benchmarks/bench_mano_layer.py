"""MANO forward throughput (vertices + 21 landmarks) of aria2mano's layer against smplx's.

Both run on the same inputs in the same process, float32, no autograd, interleaved so that
machine noise hits both alike. Reported: median hands per second over repeats, and the ratio.
A second row per batch forces aria2mano's pose-blend-shape path (the official model has
non-zero pose blend shapes; the surrogate's are zero and skipped), so the gain from that skip
is visible separately.

    python packages/aria2mano/benchmarks/bench_mano_layer.py [--out out/benchmarks]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import platform
import statistics
import time
from pathlib import Path

import numpy as np
import smplx
import torch

from aria2mano.hand.landmarks import OPENPOSE_FROM_MANO16_TIPS, TIP_VERTEX_IDS
from aria2mano.hand.layer import ManoLayer
from aria2mano.hand.model_file import load_mano, surrogate_path

BATCHES = (1, 64, 1024)


def time_call(fn, budget_s: float) -> float:
    """Seconds per call, from as many calls as fit in the budget (at least 3)."""
    fn()
    calls, start = 0, time.perf_counter()
    while calls < 3 or time.perf_counter() - start < budget_s:
        fn()
        calls += 1
    return (time.perf_counter() - start) / calls


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/benchmarks"))
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--budget", type=float, default=0.4, help="seconds per measurement")
    args = parser.parse_args()
    torch.manual_seed(0)

    model = load_mano("right")
    ref = smplx.MANO(str(surrogate_path("right")), use_pca=False, flat_hand_mean=True)
    ours = ManoLayer(model, validate=False)
    posed_model = dataclasses.replace(model, posedirs=np.full_like(model.posedirs, 1e-9))
    ours_posedirs = ManoLayer(posed_model, validate=False)
    tips = torch.tensor(TIP_VERTEX_IDS)
    order = torch.tensor(OPENPOSE_FROM_MANO16_TIPS)

    rows = []
    with torch.inference_mode():
        for batch in BATCHES:
            betas, orient = torch.randn(batch, 10), torch.randn(batch, 3)
            pose, transl = 0.5 * torch.randn(batch, 45), 0.1 * torch.randn(batch, 3)

            inputs = (betas, orient, pose, transl)

            def run_smplx(b=betas, o=orient, p=pose, t=transl) -> torch.Tensor:
                out = ref(betas=b, global_orient=o, hand_pose=p, transl=t)
                return torch.cat([out.joints, out.vertices[:, tips]], 1)[:, order]

            fns = {
                "smplx": run_smplx,
                "aria2mano": lambda x=inputs: ours(*x).landmarks,
                "aria2mano (pose blend shapes on)": lambda x=inputs: ours_posedirs(*x).landmarks,
            }
            assert (fns["smplx"]() - fns["aria2mano"]()).abs().max() < 1e-5
            samples: dict[str, list[float]] = {k: [] for k in fns}
            for _ in range(args.repeats):
                for name, fn in fns.items():
                    samples[name].append(batch / time_call(fn, args.budget))
            base = statistics.median(samples["smplx"])
            for name, values in samples.items():
                rate = statistics.median(values)
                rows.append(
                    {"batch": batch, "impl": name, "hands_per_s": rate, "ratio_vs_smplx": rate / base}
                )

    machine = f"{platform.machine()}, {torch.get_num_threads()} torch threads, torch {torch.__version__}"
    lines = [
        "| batch | implementation | hands/s (median) | × smplx |",
        "|---:|---|---:|---:|",
        *[
            f"| {r['batch']} | {r['impl']} | {r['hands_per_s']:,.0f} | {r['ratio_vs_smplx']:.2f} |"
            for r in rows
        ],
    ]
    table = "\n".join(lines)
    print(f"MANO forward, float32, no grad — {machine}\n\n{table}")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "mano_layer.json").write_text(json.dumps({"machine": machine, "rows": rows}, indent=2))
    (args.out / "mano_layer.md").write_text(table + "\n")


if __name__ == "__main__":
    main()
