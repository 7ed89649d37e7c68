"""The training loop: ``hug train`` on one process, ``torchrun -m hug_grasp.train`` for DDP.

    hug train --data DATASET --hand-check -o RUN [--config small] [--steps N] [--batch B]
    torchrun --nproc-per-node 2 -m hug_grasp.train --data DATASET -o RUN --config small

Under torchrun every rank reads its own share of the shards (``GraspStream`` splits by rank and
worker), gradients are averaged by DistributedDataParallel (gloo on CPU, NCCL on GPU), and rank 0
writes the logs and checkpoints: ``RUN/log.csv`` (step, losses, learning rate), ``RUN/last/``
(the checkpoint, EMA weights, with ``trainer_state.*`` for ``--resume``) and
``RUN/weights_rank<r>.sha256`` (a digest of each rank's weights: equal across ranks, written
only by a run that finished).

RUN/last is saved every ``save_every`` steps, every ``save_every_min`` minutes, and when SIGINT
or SIGTERM stops the run (after the step in progress; a second signal stops it at once): the
run then raises ``TrainingStopped``, and ``--resume`` continues from that step.
"""

from __future__ import annotations

import contextlib
import copy
import csv
import hashlib
import itertools
import os
import signal
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import torch
import torch.distributed as dist
from torch.utils.data import DataLoader

from hug_grasp.data.dataset import Dataset, open_datasets
from hug_grasp.data.normalise import Normaliser
from hug_grasp.data.samples import SampleParams
from hug_grasp.data.stream import GraspStream, StreamParams, collate
from hug_grasp.errors import InputError
from hug_grasp.hand.kinematics import HandKinematics
from hug_grasp.io.atomic import atomic_path, remove_temporaries
from hug_grasp.io.canonical_hand import CanonicalHand, load_canonical_hand
from hug_grasp.io.checkpoint import load_checkpoint, save_checkpoint
from hug_grasp.model.hug_model import HugConfig, HugModel
from hug_grasp.training.trainer import TrainConfig, Trainer


class TrainingStopped(Exception):
    """SIGINT or SIGTERM stopped ``train`` after step ``step`` of ``steps``; ``folder`` (RUN/last)
    holds that step for ``--resume``."""

    def __init__(self, signum: int, step: int, steps: int, folder: Path) -> None:
        self.signum, self.step, self.steps, self.folder = signum, step, steps, folder
        super().__init__(f"{signal.Signals(signum).name} at step {step} of {steps}")


@contextlib.contextmanager
def stop_requests() -> Iterator[list[int]]:
    """While inside, the first SIGINT or SIGTERM is noted, not acted on: the list yielded gets
    its number, and the loop stops at the end of its step. A second one gets the handler that
    was there before (Ctrl-C's KeyboardInterrupt, SIGTERM's exit). Outside the main thread, where
    Python cannot install handlers, nothing is noted."""
    got: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield got
        return
    previous = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}

    def note(signum: int, frame) -> None:
        if got:  # the second: what the signal did before
            for s, handler in previous.items():
                signal.signal(s, handler)
            signal.raise_signal(signum)
            return
        got.append(signum)

    for s in previous:
        signal.signal(s, note)
    try:
        yield got
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


def _leave_stops_to_the_main_process(worker_id: int) -> None:
    """In each loader worker: SIGINT and SIGTERM ignored. Ctrl-C and a scheduler's SIGTERM
    (Slurm's ``scancel``) reach the whole process group; a worker that died of them would end
    the run with "DataLoader worker killed" before the main process saved its step. The main
    process stops at the end of its step (:func:`stop_requests`) and closes the workers; a
    worker whose main process is gone exits by itself (the loader's watchdog)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)


def _digest(model: torch.nn.Module) -> str:
    """sha256 of the parameters (not buffers: BatchNorm statistics are per rank, as in DDP)."""
    h = hashlib.sha256()
    for name, tensor in sorted(model.named_parameters()):
        h.update(name.encode())
        h.update(tensor.detach().cpu().contiguous().numpy().tobytes())
    return h.hexdigest()


def batches(
    data: list[Dataset],
    params: StreamParams,
    batch: int,
    rank: int,
    world: int,
    *,
    workers: int,
    skip: int = 0,
    cache: SampleCache | None = None,
) -> Iterator[dict]:
    """Endless batches: epoch after epoch of this rank's shards, the first ``skip`` left out.

    The stream is a function of the seed and the epoch, so a resumed run that skips the batches
    its checkpoint has seen trains on exactly what the uninterrupted run would have (the skipped
    ones are still decoded: a few ms per sample; from a ``cache``, none is). A rank without data
    would spin while the others wait for it in all-reduce, so an empty epoch is an error."""
    epochs = (
        _epochs(data, params, batch, rank, world, workers)
        if cache is None
        else cache.epochs(batch, seed=params.seed, rank=rank)
    )
    return itertools.islice(epochs, skip, None)


def _epochs(data: list[Dataset], params: StreamParams, batch: int, rank: int, world: int, workers: int):
    epoch = 0
    while True:
        stream = GraspStream(data, params, rank=rank, world_size=world, epoch=epoch)
        loader = DataLoader(
            stream,
            batch_size=batch,
            num_workers=workers,
            collate_fn=collate,
            drop_last=True,
            worker_init_fn=_leave_stops_to_the_main_process if workers else None,
        )
        count = 0
        for item in loader:
            count += 1
            yield item
        if count == 0:
            raise _no_full_batch(data, batch, rank, world, workers, len(stream.shards))
        epoch += 1


def _no_full_batch(data: list[Dataset], batch: int, rank: int, world: int, workers: int, shards: int):
    return InputError(
        f"{', '.join(str(d.root) for d in data)}: rank {rank} got no full batch of {batch}: "
        f"{shards} shards for {world} ranks x {max(workers, 1)} workers (train with a "
        "smaller batch_size or fewer workers, or export with a smaller shard_size)"
    )


def _one(sample: Any) -> Any:
    return sample  # the loader's collate for single samples: unchanged (picklable for workers)


class SampleCache:
    """This rank's training samples, each entry's made once (``train.sample_cache``): one pass of
    the stream, without ``drop``'s keys (the image, when the model reads none). ``epochs``
    yields batches of seeded permutations of them, so a resumed run skips its seen batches at
    no cost and trains on what the uninterrupted run would have."""

    def __init__(
        self,
        data: list[Dataset],
        params: StreamParams,
        rank: int,
        world: int,
        *,
        workers: int,
        drop: tuple[str, ...] = (),
        progress: bool = False,
    ) -> None:
        from tqdm import tqdm

        self.data, self.rank, self.world, self.workers = data, rank, world, workers
        stream = GraspStream(data, replace(params, shuffle_buffer=0), rank=rank, world_size=world)
        self.shards = len(stream.shards)
        loader = DataLoader(
            stream,
            batch_size=None,
            num_workers=workers,
            collate_fn=_one,
            worker_init_fn=_leave_stops_to_the_main_process if workers else None,
        )
        total = (
            sum(
                len(d.subset_keys(params.subset))
                if params.subset
                else d.doc.get("counts", {}).get("entries") or 0
                for d in data
            )
            // world
        )
        self.samples = [
            {k: v for k, v in sample.items() if k not in drop}
            for sample in tqdm(loader, desc="cache samples", total=total or None, disable=not progress)
        ]

    def epochs(self, batch: int, *, seed: int, rank: int) -> Iterator[dict]:
        if len(self.samples) < batch:
            raise _no_full_batch(self.data, batch, self.rank, self.world, self.workers, self.shards)
        epoch = 0
        while True:
            order = np.random.default_rng([seed, epoch, rank]).permutation(len(self.samples))
            for start in range(0, len(order) - batch + 1, batch):
                yield collate([self.samples[i] for i in order[start : start + batch]])
            epoch += 1


def training_stream(
    model_cfg: HugConfig, train_cfg: TrainConfig, *, subset: str | None = None
) -> StreamParams:
    """What ``hug train`` streams for these configs: the model's crop and frame, the training
    query and augmentations, the run's seed."""
    sample = SampleParams(
        n_points=model_cfg.num_points,
        radius_m=model_cfg.crop_radius_m,
        roll_deg=train_cfg.augment_roll_deg,
        colour_jitter=train_cfg.augment_colour_jitter,
        frame=model_cfg.frame,
        query=train_cfg.query,
    )
    return StreamParams(sample, subset=subset, seed=train_cfg.seed)


def fit_normaliser(
    data: list[Dataset], params: StreamParams, cache: SampleCache | None = None, *, world: int = 1
) -> Normaliser:
    """The target statistics of the first 2000 samples, the same on every rank: from the
    unshuffled stream, or from the cache when one rank holds all of it."""
    if cache is not None and world == 1:
        return Normaliser.fit(cache.samples, limit=2000)
    return Normaliser.fit(GraspStream(data, replace(params, shuffle_buffer=0)), limit=2000)


@dataclass(frozen=True)
class BenchValidation:
    """``--bench``: every ``every`` steps the EMA weights predict the benchmark's val views,
    ``aria2mesh bench eval`` scores them, and the best success rate's checkpoint is kept."""

    bench: Path
    every: int = 1000
    samples: int = 2
    steps: int = 50


def validate(trainer: Trainer, hand, val: BenchValidation, out: Path) -> dict:
    """The ``all`` metric table of the current EMA weights on the val split."""
    from hug_grasp.evaluation.bench import run_bench
    from hug_grasp.hand.posing import HandPosing
    from hug_grasp.prediction.predictor import Predictor

    model = copy.deepcopy(trainer.model)
    model.load_state_dict(trainer.ema_state_dict())
    predictor = Predictor(
        model.eval(),
        state_mean=trainer.normaliser.mean.cpu().numpy(),
        state_std=trainer.normaliser.std.cpu().numpy(),
        posing=HandPosing(hand),
        hand_checksum=hand.checksum,
        side=hand.side,
        device=trainer.device,
    )
    return run_bench(
        predictor, val.bench, out, split="val", samples=val.samples, steps=val.steps, progress=False
    )


def train(
    data: Path | list[Path],
    out: Path,
    model_cfg: HugConfig,
    train_cfg: TrainConfig,
    *,
    dinov2: str | None = None,
    workers: int = 0,
    subset: str | None = None,
    resume: bool = False,
    log_every: int = 1,
    progress: bool = True,
    bench: BenchValidation | None = None,
    tensorboard: bool = False,
    save_every: int | None = 500,
    save_every_min: float | None = 10.0,
) -> dict:
    """Train on one dataset folder or several mixed (one hand); returns the last losses. Runs
    under torchrun when WORLD_SIZE is set.

    Every ``save_every`` steps, every ``save_every_min`` minutes, at the end and when a signal
    stops the run (module docstring) RUN/last/ gets the checkpoint and the trainer state: a run
    killed outright loses at most that much to ``resume``.

    Raises ``TrainingStopped`` after SIGINT or SIGTERM, with RUN/last saved."""
    with stop_requests() as stop:
        return _train(
            data,
            out,
            model_cfg,
            train_cfg,
            stop,
            dinov2=dinov2,
            workers=workers,
            subset=subset,
            resume=resume,
            log_every=log_every,
            progress=progress,
            bench=bench,
            tensorboard=tensorboard,
            save_every=save_every,
            save_every_min=save_every_min,
        )


@dataclass(frozen=True)
class ProcessGroup:
    """This process's place in the run: ``world`` ranks, this one ``rank``, on ``device``."""

    world: int
    rank: int
    device: torch.device

    @classmethod
    def join(cls) -> ProcessGroup:
        """From torchrun's environment (one process without it), the group initialised when
        there are several ranks (NCCL on GPUs, gloo on CPUs)."""
        world = int(os.environ.get("WORLD_SIZE", "1"))
        if world > 1 and not dist.is_initialized():
            dist.init_process_group("nccl" if torch.cuda.is_available() else "gloo")
        cuda = torch.cuda.is_available()
        device = torch.device(f"cuda:{int(os.environ.get('LOCAL_RANK', 0))}" if cuda else "cpu")
        return cls(world, int(os.environ.get("RANK", "0")), device)

    def barrier(self) -> None:
        if self.world > 1:
            dist.barrier()

    def leave(self) -> None:
        if self.world > 1:
            dist.barrier()
            dist.destroy_process_group()


class RunLog:
    """Rank 0's logs of a run in ``out``: ``log.csv`` (a row per ``log_every`` steps),
    ``bench.csv`` (the validations) and, with ``tensorboard``, the same scalars there. A run
    resumed at ``step`` drops the rows logged after it (they are redone)."""

    def __init__(self, out: Path, *, step: int, rank: int, log_every: int, tensorboard: bool) -> None:
        self.path, self.bench_path = out / "log.csv", out / "bench.csv"
        self.on, self.log_every, self.writer = rank == 0, log_every, None
        if not self.on:
            return
        if step == 0:
            with open(self.path, "w", newline="") as f:
                csv.writer(f).writerow(["step", "loss", "velocity", "landmarks_m", "lr"])
        else:  # an interrupted run logged steps its checkpoint does not have
            for path in (self.path, self.bench_path):
                _keep_rows_up_to(path, step)
        if tensorboard:
            try:
                from torch.utils.tensorboard import SummaryWriter
            except ImportError:
                raise InputError(
                    "tensorboard: needs the tensorboard package (pip install 'hug-grasp[tensorboard]')",
                    param="tensorboard",
                ) from None
            self.writer = SummaryWriter(str(out / "tensorboard"), purge_step=step + 1)

    def step(self, step: int, losses: dict[str, float], lr: float) -> None:
        if not self.on or step % self.log_every:
            return
        with open(self.path, "a", newline="") as f:
            csv.writer(f).writerow([step, *losses.values(), lr])
        if self.writer is not None:
            for name, value in losses.items():
                self.writer.add_scalar(f"train/{name}", value, step)

    def validation(self, step: int, sr: float, grasps: int) -> None:
        _append_bench(self.bench_path, step, sr, grasps)
        if self.writer is not None:
            self.writer.add_scalar("val/success_rate_pct", sr, step)

    def close(self) -> None:
        if self.writer is not None:
            self.writer.close()


@dataclass(frozen=True)
class RunSaver:
    """What a checkpoint of this run holds besides the trainer's weights: the model and training
    configs, the normaliser, the hand, and the data it came from."""

    trainer: Trainer
    model_cfg: HugConfig
    train_cfg: TrainConfig
    normaliser: Normaliser
    hand: CanonicalHand
    hand_file: Path
    sources: dict

    def checkpoint(self, folder: Path, extra: dict | None = None) -> None:
        """The EMA weights and their config in ``folder`` (``io/checkpoint.py``)."""
        save_checkpoint(
            folder,
            self.trainer.ema_state_dict(),
            self.model_cfg,
            self.normaliser,
            self.hand.checksum,
            side=self.hand.side,
            step=self.trainer.step_count,
            train=vars(self.train_cfg),
            ema=True,
            seed=self.train_cfg.seed,
            hand_file=self.hand_file,
            extra={**self.sources, **(extra or {})},
        )

    def last(self, out: Path) -> None:
        """``out/last``: the checkpoint and the trainer state that ``--resume`` continues from."""
        self.checkpoint(out / "last")
        self.trainer.save_state(out / "last")


def _train(
    data: Path | list[Path],
    out: Path,
    model_cfg: HugConfig,
    train_cfg: TrainConfig,
    stop: list[int],
    *,
    dinov2: str | None,
    workers: int,
    subset: str | None,
    resume: bool,
    log_every: int,
    progress: bool,
    bench: BenchValidation | None,
    tensorboard: bool,
    save_every: int | None,
    save_every_min: float | None,
) -> dict:
    from tqdm import tqdm

    group = ProcessGroup.join()
    torch.manual_seed(train_cfg.seed)  # the same initial weights on every rank
    datasets = open_datasets(list(data) if isinstance(data, list) else [data])  # once, for every stream
    hand = load_canonical_hand(datasets[0].hand_file)
    params = training_stream(model_cfg, train_cfg, subset=subset)
    cache = None
    if train_cfg.sample_cache:
        drop = () if model_cfg.runs_image_encoder else ("image",)
        cache = SampleCache(
            datasets, params, group.rank, group.world, workers=workers, drop=drop, progress=progress
        )
    normaliser = fit_normaliser(datasets, params, cache, world=group.world)
    model = HugModel(model_cfg, dinov2).to(group.device)
    kin = HandKinematics(hand).to(group.device)
    trainer = Trainer(model, kin, normaliser, train_cfg, group.device)
    if resume and (out / "last" / "trainer_state.safetensors").exists():
        _check_same_targets(out / "last", normaliser, model_cfg)
        trainer.load_state(out / "last")
    if group.world > 1:  # the step goes through DDP (gradient averaging); naming and saving use the model
        ids = [group.device.index] if group.device.type == "cuda" else None
        trainer.forward = torch.nn.parallel.DistributedDataParallel(model, device_ids=ids)
    out.mkdir(parents=True, exist_ok=True)
    log = RunLog(out, step=trainer.step_count, rank=group.rank, log_every=log_every, tensorboard=tensorboard)
    if group.rank == 0:  # what a run killed outright left half-written
        for folder in (out, out / "last", out / "best"):
            remove_temporaries(folder)
    sources = {
        "data": [
            {"path": str(d.root), "source": d.source, "entries": d.doc.get("counts", {}).get("entries")}
            for d in datasets
        ],
        "subset": subset,
    }
    saver = RunSaver(trainer, model_cfg, train_cfg, normaliser, hand, datasets[0].hand_file, sources)
    best = _best_so_far(out / "bench.csv")
    source = batches(
        datasets,
        params,
        train_cfg.batch_size,
        group.rank,
        group.world,
        workers=workers,
        skip=trainer.step_count,
        cache=cache,
    )
    bar = tqdm(
        total=train_cfg.steps,
        initial=trainer.step_count,
        desc="train",
        disable=not progress or group.rank != 0,
    )
    last = {}
    saved_at = time.monotonic()
    while trainer.step_count < train_cfg.steps:
        if _stopping(stop, group.world, group.device):
            break
        try:
            batch = next(source)
        except Exception:
            if stop:  # Ctrl-C reached the loader's workers too; the last step is whole
                break
            raise
        parts = trainer.step(batch)
        last = {
            "loss": parts.total.item(),
            "velocity": parts.velocity.item(),
            "landmarks_m": parts.landmarks.item(),
        }
        log.step(trainer.step_count, last, float(trainer.scheduler.get_last_lr()[0]))
        done = trainer.step_count == train_cfg.steps
        if bench is not None and (trainer.step_count % bench.every == 0 or done):
            if group.rank == 0:
                sr, best = _validate_and_keep_best(saver, hand, bench, out, log, best)
                bar.set_postfix(val_sr=f"{sr:.1f}%", best=f"{best:.1f}%")
            group.barrier()  # the other ranks wait while rank 0 evaluates
        # After the validation: a run killed between the two redoes the validation on resume.
        due_steps = save_every and trainer.step_count % save_every == 0
        due_time = save_every_min and time.monotonic() - saved_at >= 60 * save_every_min
        if group.rank == 0 and (due_steps or due_time) and not done:
            saver.last(out)
            saved_at = time.monotonic()
        bar.update()
    bar.close()
    log.close()
    if stop and trainer.step_count < train_cfg.steps:
        if group.rank == 0:
            saver.last(out)
        group.leave()
        raise TrainingStopped(stop[0], trainer.step_count, train_cfg.steps, out / "last")
    (out / f"weights_rank{group.rank}.sha256").write_text(_digest(model) + "\n")
    if group.rank == 0:
        saver.last(out)
    group.leave()
    return last


def _validate_and_keep_best(
    saver: RunSaver, hand, bench: BenchValidation, out: Path, log: RunLog, best: float | None
) -> tuple[float, float]:
    """Rank 0's validation at this step (:func:`validate`), logged; ``out/best`` saved when its
    SR beats ``best``. Returns this step's SR and the best so far."""
    step = saver.trainer.step_count
    table = validate(saver.trainer, hand, bench, out / "bench" / f"step_{step:07d}")
    sr = table.get("success_rate_pct", {}).get("mean") or 0.0
    log.validation(step, sr, table.get("grasps", 0))
    if best is None or sr > best:
        best = sr
        saver.checkpoint(
            out / "best", {"bench": {"path": str(bench.bench), "split": "val", "success_rate_pct": sr}}
        )
    return sr, best


def _check_same_targets(last: Path, normaliser: Normaliser, model_cfg: HugConfig) -> None:
    """A resumed run must see the targets its weights were trained on: the normalisation fitted
    now (a function of the data, the subset and the seed) must be RUN/last's, and so must the
    model's config. An ``InputError`` naming RUN/last otherwise (other --data, --subset, --seed
    or --config than the run started with)."""
    import numpy as np

    saved = load_checkpoint(last)
    if saved.config != model_cfg:
        raise InputError(f"{last}: resumed with another config than the run was started with")
    for name, before, now in (
        ("mean", saved.state_mean, normaliser.mean),
        ("std", saved.state_std, normaliser.std),
    ):
        if not np.allclose(before, now.numpy(), rtol=1e-5, atol=1e-7):
            raise InputError(
                f"{last}: resumed with other training data than the run was started with (its target "
                f"normalisation's {name} differs); resume with the same data, subset and seed, or train "
                "into a new output folder"
            )


def _stopping(stop: list[int], world: int, device: torch.device) -> bool:
    """Whether a signal asked the run to stop; under DDP, whether any rank got one (every rank
    then stops at the same step, none is left waiting in an all-reduce)."""
    if world == 1:
        return bool(stop)
    flag = torch.tensor([float(bool(stop))], device=device)
    dist.all_reduce(flag, op=dist.ReduceOp.MAX)
    if flag.item() > 0 and not stop:
        stop.append(signal.SIGTERM)  # another rank's
    return bool(stop)


def _keep_rows_up_to(path: Path, step: int) -> None:
    """Drop the rows of a ``step,...`` CSV log after ``step`` (rewritten atomically)."""
    if not path.exists():
        return
    with open(path, newline="") as f:  # the csv module's own line endings, kept
        lines = f.readlines()
    kept = lines[:1] + [line for line in lines[1:] if int(line.split(",", 1)[0]) <= step]
    if len(kept) < len(lines):
        with atomic_path(path) as tmp, open(tmp, "w", newline="") as f:
            f.writelines(kept)


def _best_so_far(path: Path) -> float | None:
    """The best val SR in ``RUN/bench.csv`` (a resumed run keeps its best checkpoint)."""
    if not path.exists():
        return None
    with open(path, newline="") as f:
        rates = [float(r["success_rate_pct"]) for r in csv.DictReader(f)]
    return max(rates) if rates else None


def _append_bench(path: Path, step: int, sr: float, grasps: int) -> None:
    new = not path.exists()
    with open(path, "a", newline="") as f:
        if new:
            csv.writer(f).writerow(["step", "success_rate_pct", "grasps"])
        csv.writer(f).writerow([step, sr, grasps])
