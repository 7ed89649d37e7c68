"""``hug train``: a thin command over ``training.loop.train`` (torch is imported only when it runs).

Under torchrun, ``python -m hug_grasp.train`` runs this same command on every rank."""

from __future__ import annotations

import os
import signal
from dataclasses import replace
from pathlib import Path

import click

from hug_grasp.cli_errors import OutputPath, reports_input_errors
from hug_grasp.errors import InputError


@click.command("train", context_settings={"help_option_names": ["-h", "--help"]})
@click.option(
    "--data",
    type=click.Path(exists=True, file_okay=False, path_type=Path),
    required=True,
    multiple=True,
    help="A hug.dataset folder (dataset.json): from aria2mano export (recordings) or aria2mesh bench "
    "pairs (synthetic). Repeat to train on several together (one canonical hand).",
)
@click.option(
    "--require-source",
    type=click.Choice(["recordings", "synthetic"]),
    multiple=True,
    help="Refuse to start unless --data holds a dataset of this source (repeatable): the shipped "
    "recipe passes recordings, so that synthetic pairs can join the human grasps but not replace them.",
)
@click.option("-o", "--output", type=OutputPath(folder=True), required=True, help="Run folder.")
@click.option(
    "--config",
    default="default",
    show_default=True,
    help="default (the paper's model, needs --dinov2), small (CPU-sized), an ablation (no_crop, no_painting, "
    "no_3d_loss, points_only, rgb_only) or a hug.train_config JSON file.",
)
@click.option(
    "--base",
    type=click.Choice(["default", "small"]),
    default=None,
    help="Put the config on this base instead of its own, e.g. --config no_3d_loss --base small: "
    "the paper's ablation on the CPU model and budget.",
)
@click.option(
    "--dinov2", type=click.Path(path_type=Path), default=None, help="DINOv2-B/14-reg4 weights ($HUG_DINOV2)."
)
@click.option(
    "--steps",
    type=click.IntRange(1),
    default=None,
    help="Default: the config's (default: the paper's 100000; small: 2000).",
)
@click.option(
    "--batch",
    type=click.IntRange(1),
    default=None,
    help="Per rank. Default: the config's (default: the paper's 128; small: 8).",
)
@click.option(
    "--lr",
    type=click.FloatRange(0, min_open=True),
    default=None,
    help="Default: the paper's 1e-4 (point encoder 4x).",
)
@click.option(
    "--warmup",
    type=click.IntRange(0),
    default=None,
    help="Warm-up steps. Default: the config's (default: 5000; small: 100).",
)
@click.option(
    "--workers", type=click.IntRange(0), default=2, show_default=True, help="Loader workers per rank."
)
@click.option(
    "--subset",
    default=None,
    help="Train on a nested subset of the data: a name from dataset.json's subsets (e.g. 25k; "
    "every --data must have it). Default: all entries.",
)
@click.option(
    "--seed",
    type=click.IntRange(0),
    default=0,
    show_default=True,
    help="Seed of the initial weights and the data stream (order, augmentation); --resume needs the same.",
)
@click.option("--resume", is_flag=True, help="Continue from RUN/last/trainer_state.*.")
@click.option(
    "--bench",
    "bench",
    type=click.Path(path_type=Path),
    default=None,
    help="A HUG-Bench folder: validate on its val split and keep the best checkpoint in RUN/best.",
)
@click.option(
    "--bench-every",
    type=click.IntRange(1),
    default=1000,
    show_default=True,
    help="Steps between validations.",
)
@click.option(
    "--bench-samples",
    type=click.IntRange(1),
    default=2,
    show_default=True,
    help="Grasps per object and view when validating.",
)
@click.option(
    "--save-every",
    type=click.IntRange(1),
    default=500,
    show_default=True,
    help="Steps between saves of RUN/last (what --resume continues from).",
)
@click.option(
    "--save-every-min",
    type=click.FloatRange(0, min_open=True),
    default=10.0,
    show_default=True,
    help="Minutes between saves of RUN/last, whichever of the two comes first. SIGINT (Ctrl-C) and "
    "SIGTERM save it too, after the step in progress, and exit 130 and 143.",
)
@click.option("--tensorboard", is_flag=True, help="Also log to RUN/tensorboard (needs tensorboard).")
@reports_input_errors
def main(
    *,
    data: tuple[Path, ...],
    require_source: tuple[str, ...],
    output: Path,
    config: str,
    base: str | None,
    dinov2: Path | None,
    steps: int | None,
    batch: int | None,
    lr: float | None,
    warmup: int | None,
    workers: int,
    subset: str | None,
    seed: int,
    resume: bool,
    bench: Path | None,
    bench_every: int,
    bench_samples: int,
    save_every: int,
    save_every_min: float,
    tensorboard: bool,
) -> None:
    """Train the grasp model with flow matching (the paper's settings by default).

    Writes RUN/log.csv, RUN/last/ (checkpoint + trainer state for --resume) and, with --bench,
    RUN/bench.csv, RUN/bench/step_*/ (aria2mesh results) and RUN/best/ (the best val SR).
    """
    from hug_grasp.data.dataset import open_datasets, require_sources
    from hug_grasp.training.configs import load_config
    from hug_grasp.training.loop import BenchValidation, TrainingStopped, train

    if require_source:
        datasets = open_datasets(data)  # a missing or foreign dataset is named by its own file
        try:
            require_sources(datasets, require_source)
        except InputError as exc:
            raise InputError(f"--data: {exc} (--require-source {' '.join(require_source)})") from None
    changes = {
        k: v
        for k, v in {"steps": steps, "batch_size": batch, "warmup": warmup, "seed": seed}.items()
        if v is not None
    }
    cfg, train_cfg, _ = load_config(config, base)
    if lr is not None:
        train_cfg = train_cfg.with_lr(lr)
    weights = None if dinov2 is None else str(dinov2)
    val = None if bench is None else BenchValidation(bench, bench_every, bench_samples)
    try:
        result = train(
            list(data),
            output,
            cfg,
            replace(train_cfg, **changes),
            dinov2=weights,
            workers=workers,
            subset=subset,
            resume=resume,
            bench=val,
            tensorboard=tensorboard,
            save_every=save_every,
            save_every_min=save_every_min,
        )
    except TrainingStopped as stopped:
        if int(os.environ.get("RANK", "0")) == 0:
            click.echo(
                f"error: interrupted ({signal.Signals(stopped.signum).name}) after step {stopped.step} "
                f"of {stopped.steps}; {stopped.folder} holds it (--resume continues)",
                err=True,
            )
        raise click.exceptions.Exit(128 + stopped.signum) from None
    if int(os.environ.get("RANK", "0")) == 0:
        click.echo(f"trained: loss {result.get('loss', float('nan')):.4f} -> {output / 'last'}")
