"""Training throughput: samples per second of ``hug train``'s step, data included, per config.

For each config, the loop's own pieces (``training/loop.py``: the stream or the sample cache,
the normaliser, the model, ``Trainer.step``) on one dataset: a few warm-up steps, then
``--steps`` timed steps at the config's batch (or ``--batch``). A config with
``train.sample_cache`` first makes its cache, timed apart. The baseline is the first config,
measured in the same run: `rgb_only` on the small base (the shipped model before 2026-12-25),
the PointNet shape code streamed, and the percentile shape code from its cache.

    python packages/hug/benchmarks/bench_training.py DATASET [--steps 20] [--batch B]
        [--workers 1] [--out out/benchmarks]

The cached config needs at least one batch of entries (256 by default).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from dataclasses import replace
from pathlib import Path

import torch

from hug_grasp.data.dataset import open_datasets
from hug_grasp.hand.kinematics import HandKinematics
from hug_grasp.io.canonical_hand import load_canonical_hand
from hug_grasp.model.hug_model import HugModel
from hug_grasp.training.configs import load_config
from hug_grasp.training.loop import SampleCache, batches, fit_normaliser, training_stream
from hug_grasp.training.trainer import Trainer

CONFIGS = (
    ("rgb_only", "small"),
    ("shape_only_gravity_click_groups", None),
    ("shape_percentiles_gravity_click_groups", None),
)
WARMUP = 3


def measure(
    dataset: Path, config: str, base: str | None, *, steps: int, batch: int | None, workers: int
) -> dict:
    model_cfg, train_cfg, _ = load_config(config, base)
    if batch is not None:
        train_cfg = replace(train_cfg, batch_size=batch)
    datasets = open_datasets([dataset])
    hand = load_canonical_hand(datasets[0].hand_file)
    params = training_stream(model_cfg, train_cfg)
    cache, cache_s = None, 0.0
    if train_cfg.sample_cache:
        start = time.perf_counter()
        drop = () if model_cfg.runs_image_encoder else ("image",)
        cache = SampleCache(datasets, params, 0, 1, workers=workers, drop=drop)
        cache_s = time.perf_counter() - start
    normaliser = fit_normaliser(datasets, params, cache)
    torch.manual_seed(0)
    trainer = Trainer(HugModel(model_cfg), HandKinematics(hand), normaliser, train_cfg)
    source = batches(datasets, params, train_cfg.batch_size, 0, 1, workers=workers, cache=cache)
    for _ in range(WARMUP):
        trainer.step(next(source))
    start = time.perf_counter()
    for _ in range(steps):
        trainer.step(next(source))
    seconds = time.perf_counter() - start
    return {
        "config": config,
        "batch": train_cfg.batch_size,
        "cached": cache is not None,
        "cache_s": round(cache_s, 2),
        "step_s": seconds / steps,
        "samples_per_s": steps * train_cfg.batch_size / seconds,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dataset", type=Path)
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--batch", type=int, default=None, help="One batch for every config.")
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--out", type=Path, default=Path("out/benchmarks"))
    args = parser.parse_args()
    torch.set_num_threads(1)  # as the recipe trains: one thread per run
    run = dict(steps=args.steps, batch=args.batch, workers=args.workers)
    rows = [measure(args.dataset, config, base, **run) for config, base in CONFIGS]
    base = rows[0]["samples_per_s"]
    machine = f"{platform.machine()}, {os.cpu_count()} cores, torch {torch.__version__}, one thread"
    lines = [
        f"training throughput on {machine}, {args.dataset}",
        "",
        "| config | batch | cache s | s/step | samples/s | × rgb_only |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    lines += [
        f"| {r['config']} | {r['batch']} | {r['cache_s'] if r['cached'] else '–'} | {r['step_s']:.3f} "
        f"| {r['samples_per_s']:.0f} | {r['samples_per_s'] / base:.1f} |"
        for r in rows
    ]
    print("\n".join(lines))
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "training.md").write_text("\n".join(lines) + "\n")
    (args.out / "training.json").write_text(json.dumps({"machine": machine, "rows": rows}, indent=1) + "\n")


if __name__ == "__main__":
    main()
