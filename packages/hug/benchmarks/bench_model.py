"""Model timings: ``predict`` latency at K = 1 and K = 16, and training step time per config.

- predict: the default (paper) config with randomly initialised weights (DINOv2 built without
  its file: the timing does not depend on the values) on one synthetic 640 x 480 RGB-D frame,
  50 Euler steps; the whole ``predict_frame`` (view, crop, encoder, flow, landmarks) is timed,
  median of ``--repeats`` after one warm-up. The ratio K = 16 / K = 1 is the figure of merit:
  the scene and the cross-attention keys are computed once, so extra samples are cheap.
- train: one optimisation step (forward, loss with the hand's kinematics, backward, AdamW, EMA)
  of the small and default configs and of every shipped config on the small base (``--config
  NAME --base small``) on a fixed random batch with the config's point count, median over
  ``--repeats``; reported as seconds per step and training samples per second (the paper:
  about 356 samples/s on two GPUs); on CUDA also the peak memory allocated by each step.

    python packages/hug/benchmarks/bench_model.py HAND.npz [--device cpu] [--out out/benchmarks]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np
import torch

from hug_grasp.data.normalise import Normaliser
from hug_grasp.hand.kinematics import HandKinematics
from hug_grasp.io.canonical_hand import load_canonical_hand
from hug_grasp.io.rgbd_frame import RgbdFrame
from hug_grasp.model.hug_model import HugConfig, HugModel
from hug_grasp.prediction.frame import predict_frame
from hug_grasp.prediction.predictor import Predictor, native_bf16
from hug_grasp.training.configs import load_config, shipped_configs
from hug_grasp.training.trainer import TrainConfig, Trainer


def synthetic_frame() -> RgbdFrame:
    """A table at 0.8 m with a box at 0.6 m under the click (320, 240)."""
    depth = np.full((480, 640), 0.8, np.float32)
    depth[180:300, 260:380] = 0.6
    rgb = np.random.default_rng(0).integers(0, 255, (480, 640, 3), dtype=np.uint8)
    K = np.array([[460.0, 0, 319.5], [0, 460.0, 239.5], [0, 0, 1]])
    return RgbdFrame(Path("synthetic.npz"), rgb, depth, K, np.eye(4))


def median_time(fn, repeats: int, sync) -> float:
    fn()  # warm-up
    sync()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        sync()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def identity_normaliser() -> Normaliser:
    return Normaliser(torch.zeros(99), torch.ones(99))


def fixed_batch(b: int, device: torch.device, n_points: int = 4096) -> dict:
    g = torch.Generator().manual_seed(0)
    rot = torch.linalg.qr(torch.randn(b, 3, 3, generator=g))[0]
    target = torch.cat(
        [
            torch.randn(b, 3, generator=g) * 0.05,
            rot[:, :, :2].transpose(1, 2).reshape(b, 6),
            torch.tensor([1.0, 0, 0, 0, 1, 0]).repeat(b, 15),
        ],
        1,
    )
    batch = {
        "image": torch.randint(0, 255, (b, 3, 224, 224), dtype=torch.uint8, generator=g),
        "points": torch.rand(b, n_points, 3, generator=g) * 0.4 + torch.tensor([-0.2, -0.2, 0.4]),
        "colours": torch.rand(b, n_points, 3, generator=g),
        "K": torch.tensor([[200.0, 0, 111.5], [0, 200.0, 111.5], [0, 0, 1]]).expand(b, 3, 3).contiguous(),
        "query": torch.tensor([[0.0, 0.0, 0.6]]).expand(b, 3).contiguous(),
        "target": target,
    }
    return {k: v.to(device) for k, v in batch.items()}


def time_predict(kin: HandKinematics, hand, device: torch.device, repeats: int, sync) -> dict[str, float]:
    """Seconds per ``predict_frame`` call of the default config at K = 1 and K = 16, with the
    flow transformer in float32 and in bfloat16 (what ``--precision auto`` picks where native)."""
    model = HugModel(HugConfig(), load_dinov2=False).to(device).eval()
    predictor = Predictor(model, identity_normaliser(), kin, hand.checksum, hand.side, device)
    frame = synthetic_frame()
    out = {}
    for precision in ("fp32", "bf16"):
        model.flow.to(torch.float32 if precision == "fp32" else torch.bfloat16)
        for k in (1, 16):
            out[f"{precision}_k{k}"] = median_time(
                lambda k=k: predict_frame(predictor, frame, (320, 240), samples=k), repeats, sync
            )
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("hand", type=Path)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--train-batch", type=int, default=4)
    parser.add_argument("--out", type=Path, default=Path("out/benchmarks"))
    args = parser.parse_args()
    device = torch.device(args.device)
    sync = torch.cuda.synchronize if device.type == "cuda" else (lambda: None)
    hand = load_canonical_hand(args.hand)
    kin = HandKinematics(hand).to(device)
    torch.manual_seed(0)

    predict = time_predict(kin, hand, device, args.repeats, sync)

    step, peak_gb = {}, {}
    configs = [("small", HugConfig.small()), ("default", HugConfig())]
    configs += [
        (f"{name} (small base)", load_config(name, "small")[0])
        for name in shipped_configs()
        if name not in ("small", "default")
    ]
    for name, cfg in configs:
        m = HugModel(cfg, load_dinov2=False)
        trainer = Trainer(m, kin, identity_normaliser(), TrainConfig(warmup=0), device)
        batch = fixed_batch(args.train_batch, device, cfg.num_points)
        if device.type == "cuda":
            torch.cuda.reset_peak_memory_stats(device)
        step[name] = median_time(lambda t=trainer, b=batch: t.step(b), args.repeats, sync)
        if device.type == "cuda":
            peak_gb[name] = torch.cuda.max_memory_allocated(device) / 2**30
        del m, trainer

    where = (
        torch.cuda.get_device_name(device)
        if device.type == "cuda"
        else f"{platform.machine()}, {os.cpu_count()} cores"
    )
    lines = [
        f"model timings on {where} (torch {torch.__version__}, {torch.get_num_threads()} threads)",
        "",
        "| measurement | seconds |",
        "|---|---:|",
    ]
    for precision in ("fp32", "bf16"):
        for k in (1, 16):
            seconds = predict[f"{precision}_k{k}"]
            lines.append(f"| predict, default config, flow in {precision}, K = {k} | {seconds:.2f} |")
    memory = " peak GiB |" if peak_gb else ""
    lines += [
        "",
        f"| train step, batch {args.train_batch} | seconds | samples/s (paper: ~356 on two GPUs) |{memory}",
        "|---|---:|---:|" + ("---:|" if peak_gb else ""),
    ]
    lines += [
        f"| {name} | {step[name]:.2f} | {args.train_batch / step[name]:.1f} |"
        + (f" {peak_gb[name]:.1f} |" if peak_gb else "")
        for name in step
    ]
    ratios = {p: predict[f"{p}_k16"] / predict[f"{p}_k1"] for p in ("fp32", "bf16")}
    lines += [
        "",
        f"K = 16 / K = 1 (target <= 1.5x): fp32 {ratios['fp32']:.2f}x, bf16 {ratios['bf16']:.2f}x",
        f"bf16 supported natively: {native_bf16(device)}",
    ]
    args.out.mkdir(parents=True, exist_ok=True)
    doc = {
        "device": where,
        "predict_s": predict,
        "train_step_s": step,
        "train_samples_per_s": {name: args.train_batch / seconds for name, seconds in step.items()},
        "train_batch": args.train_batch,
        "train_peak_memory_gib": peak_gb,
        "k16_over_k1": ratios,
        "native_bf16": native_bf16(device),
    }
    suffix = "" if device.type == "cpu" else f"_{device.type}"
    (args.out / f"model{suffix}.json").write_text(json.dumps(doc, indent=2) + "\n")
    (args.out / f"model{suffix}.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
