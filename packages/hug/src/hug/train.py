"""Training entry point: ``hug train`` on one process, ``torchrun -m hug.train`` for DDP.

    hug train --data DATASET --hand-check -o RUN [--config small] [--steps N] [--batch B]
    torchrun --nproc-per-node 2 -m hug.train --data DATASET -o RUN --config small

Under torchrun every rank reads its own share of the shards (``GraspStream`` splits by rank and
worker), gradients are averaged by DistributedDataParallel (gloo on CPU, NCCL on GPU), and rank 0
writes the logs and checkpoints: ``RUN/log.csv`` (step, losses, learning rate), ``RUN/last/``
(the checkpoint, EMA weights, with ``trainer_state.*`` for ``--resume``) and
``RUN/weights_rank<r>.sha256`` (a digest of each rank's weights: equal across ranks).
"""

from __future__ import annotations

import csv
import hashlib
import os
from dataclasses import replace
from pathlib import Path

import click
import torch
import torch.distributed as dist
from torch.utils.data import DataLoader

from hug.data.stream import GraspStream, StreamParams, collate, read_dataset
from hug.errors import InputError
from hug.hand.kinematics import HandKinematics
from hug.io.canonical_hand import load_canonical_hand
from hug.io.checkpoint import save_checkpoint
from hug.model.hug_model import HugConfig, HugModel
from hug.training.normalise import Normaliser
from hug.training.trainer import TrainConfig, Trainer


def _digest(model: torch.nn.Module) -> str:
    """sha256 of the parameters (not buffers: BatchNorm statistics are per rank, as in DDP)."""
    h = hashlib.sha256()
    for name, tensor in sorted(model.named_parameters()):
        h.update(name.encode())
        h.update(tensor.detach().cpu().contiguous().numpy().tobytes())
    return h.hexdigest()


def batches(data: Path, params: StreamParams, batch: int, rank: int, world: int, workers: int):
    """Endless batches: epoch after epoch of this rank's shards. A rank without data would spin
    while the others wait for it in all-reduce, so an empty epoch is an error."""
    epoch = 0
    while True:
        stream = GraspStream(data, params, rank=rank, world_size=world, epoch=epoch)
        loader = DataLoader(stream, batch_size=batch, num_workers=workers, collate_fn=collate, drop_last=True)
        count = 0
        for item in loader:
            count += 1
            yield item
        if count == 0:
            raise InputError(
                f"{data}: rank {rank} got no full batch of {batch}: {len(stream.shards)} shards for"
                f" {world} ranks x {max(workers, 1)} workers (export with a smaller --shard-size)"
            )
        epoch += 1


def train(
    data: Path,
    out: Path,
    model_cfg: HugConfig,
    train_cfg: TrainConfig,
    dinov2: str | None = None,
    workers: int = 0,
    resume: bool = False,
    log_every: int = 1,
    progress: bool = True,
) -> dict:
    """Train; returns the last losses. Runs under torchrun when WORLD_SIZE is set."""
    from tqdm import tqdm

    world = int(os.environ.get("WORLD_SIZE", "1"))
    rank = int(os.environ.get("RANK", "0"))
    if world > 1 and not dist.is_initialized():
        dist.init_process_group("nccl" if torch.cuda.is_available() else "gloo")
    device = torch.device(
        f"cuda:{int(os.environ.get('LOCAL_RANK', 0))}" if torch.cuda.is_available() else "cpu"
    )
    torch.manual_seed(train_cfg.seed)  # the same initial weights on every rank
    doc = read_dataset(data)
    hand = load_canonical_hand(data / doc["hand"])
    params = StreamParams(seed=train_cfg.seed)
    normaliser = Normaliser.fit(GraspStream(data, replace(params, shuffle_buffer=0)), limit=2000)
    model = HugModel(model_cfg, dinov2).to(device)
    trainer = Trainer(model, HandKinematics(hand).to(device), normaliser, train_cfg, device)
    if resume and (out / "last" / "trainer_state.safetensors").exists():
        trainer.load_state(out / "last")
    if world > 1:  # the step goes through DDP (gradient averaging); naming and saving use the model
        ids = [device.index] if device.type == "cuda" else None
        trainer.forward = torch.nn.parallel.DistributedDataParallel(model, device_ids=ids)
    out.mkdir(parents=True, exist_ok=True)
    log_path = out / "log.csv"
    if rank == 0 and trainer.step_count == 0:
        with open(log_path, "w", newline="") as f:
            csv.writer(f).writerow(["step", "loss", "velocity", "landmarks_m", "lr"])
    source = batches(data, params, train_cfg.batch_size, rank, world, workers)
    bar = tqdm(
        total=train_cfg.steps, initial=trainer.step_count, desc="train", disable=not progress or rank != 0
    )
    last = {}
    while trainer.step_count < train_cfg.steps:
        parts = trainer.step(next(source))
        last = {
            "loss": parts.total.item(),
            "velocity": parts.velocity.item(),
            "landmarks_m": parts.landmarks.item(),
        }
        if rank == 0 and trainer.step_count % log_every == 0:
            with open(log_path, "a", newline="") as f:
                csv.writer(f).writerow(
                    [trainer.step_count, *last.values(), trainer.scheduler.get_last_lr()[0]]
                )
        bar.update()
    bar.close()
    (out / f"weights_rank{rank}.sha256").write_text(_digest(model) + "\n")
    if rank == 0:
        save_checkpoint(
            out / "last", trainer.ema_state_dict(), model_cfg, normaliser, hand.checksum, hand.side,
            step=trainer.step_count, train=vars(train_cfg), ema=True, seed=train_cfg.seed,
        )  # fmt: skip
        trainer.save_state(out / "last")
    if world > 1:
        dist.barrier()
        dist.destroy_process_group()
    return last


@click.command(context_settings={"help_option_names": ["-h", "--help"]})
@click.option(
    "--data",
    type=click.Path(exists=True, file_okay=False, path_type=Path),
    required=True,
    help="An aria2mano dataset folder (dataset.json).",
)
@click.option("-o", "--output", type=click.Path(path_type=Path), required=True, help="Run folder.")
@click.option(
    "--config",
    type=click.Choice(["default", "small"]),
    default="default",
    show_default=True,
    help="default: the paper's model (needs --dinov2); small: a CPU-sized model.",
)
@click.option(
    "--dinov2", type=click.Path(path_type=Path), default=None, help="DINOv2-B/14-reg4 weights ($HUG_DINOV2)."
)
@click.option("--steps", type=click.IntRange(1), default=None, help="Default: the paper's 100000.")
@click.option("--batch", type=click.IntRange(1), default=None, help="Per rank. Default: the paper's 128.")
@click.option("--lr", type=float, default=None, help="Default: the paper's 1e-4 (point encoder 4x).")
@click.option("--warmup", type=click.IntRange(0), default=None)
@click.option(
    "--workers", type=click.IntRange(0), default=2, show_default=True, help="Loader workers per rank."
)
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--resume", is_flag=True, help="Continue from RUN/last/trainer_state.*.")
def main(
    data: Path, output: Path, config: str, dinov2: Path | None, steps: int | None, batch: int | None,
    lr: float | None, warmup: int | None, workers: int, seed: int, resume: bool,
) -> None:  # fmt: skip
    """Train the grasp model with flow matching (DESIGN.md §4 settings by default)."""
    from hug.cli import CliError

    cfg = HugConfig() if config == "default" else HugConfig.small()
    changes = {k: v for k, v in {"steps": steps, "batch_size": batch, "warmup": warmup, "seed": seed}.items()
               if v is not None}  # fmt: skip
    if lr is not None:
        changes |= {"lr": lr, "lr_point_encoder": 4 * lr}
    try:
        weights = None if dinov2 is None else str(dinov2)
        result = train(
            data, output, cfg, replace(TrainConfig(), **changes), weights, workers=workers, resume=resume
        )
    except InputError as exc:
        raise CliError(str(exc)) from None
    if int(os.environ.get("RANK", "0")) == 0:
        click.echo(f"trained: loss {result.get('loss', float('nan')):.4f} -> {output / 'last'}")


if __name__ == "__main__":
    main()
