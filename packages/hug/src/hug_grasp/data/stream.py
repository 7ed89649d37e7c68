"""Streaming an aria2mano dataset (docs/formats.md §6) into training samples.

Shards are split across DDP ranks (``rank``/``world_size``) and then across loader workers, so
every shard is read by exactly one (rank, worker) per epoch; webdataset groups each tar's
members into entries, a shuffle buffer mixes them, and ``make_sample`` turns each into model
inputs. A named subset keeps the entries whose ``rank`` in ``index.csv`` is below its size.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
import webdataset as wds
from torch.utils.data import IterableDataset, get_worker_info

from hug_grasp.data.dataset import MEMBERS, Dataset, decode_entry, open_dataset
from hug_grasp.data.samples import SampleParams, make_sample
from hug_grasp.errors import CorruptEntry, InputError


@dataclass(frozen=True)
class StreamParams:
    sample: SampleParams = field(default_factory=SampleParams)
    shuffle_buffer: int = 1000
    subset: str | None = None
    seed: int = 0


class GraspStream(IterableDataset):
    """Training samples of one dataset (opened, or its folder) or of several opened ones mixed
    (their shards together), for one DDP rank."""

    def __init__(
        self,
        dataset: Dataset | Path | list[Dataset],
        params: StreamParams | None = None,
        rank: int = 0,
        world_size: int = 1,
        epoch: int = 0,
    ) -> None:
        if isinstance(dataset, list):
            self.datasets = dataset
        else:
            self.datasets = [dataset if isinstance(dataset, Dataset) else open_dataset(dataset)]
        self.dataset = self.datasets[0]
        self.params = params or StreamParams()
        self.shards = [s for d in self.datasets for s in d.shards]
        self.keys = (
            set().union(*(d.subset_keys(self.params.subset) for d in self.datasets))
            if self.params.subset
            else None
        )
        self.rank, self.world_size, self.epoch = rank, world_size, epoch
        self.skipped = 0

    def _by_node(self, urls: Iterator) -> Iterator:
        return itertools.islice(urls, self.rank, None, self.world_size)

    def __iter__(self) -> Iterator[dict]:
        worker = get_worker_info()
        wid = 0 if worker is None else worker.id
        rng = np.random.default_rng([self.params.seed, self.epoch, self.rank, wid])
        order = np.random.default_rng([self.params.seed, self.epoch]).permutation(len(self.shards))
        urls = [self.shards[i] for i in order]  # the same order on every rank, then split
        # webdataset's __init__.pyi imports these without re-exporting them (they are there at runtime).
        pipeline = wds.WebDataset(  # pyright: ignore[reportAttributeAccessIssue]
            urls,
            shardshuffle=False,
            nodesplitter=self._by_node,
            workersplitter=wds.split_by_worker,  # pyright: ignore[reportAttributeAccessIssue]
            empty_check=False,
        )
        if self.params.shuffle_buffer > 1:
            pipeline = pipeline.shuffle(self.params.shuffle_buffer, rng=_PyRandom(rng))
        for raw in pipeline:
            if self.keys is not None and raw["__key__"] not in self.keys:
                continue
            try:
                yield make_sample(
                    decode_entry({k: raw[k] for k in MEMBERS if k in raw}), self.params.sample, rng
                )
            except CorruptEntry as error:  # NaN or inf: never trained on, never skipped in silence
                raise CorruptEntry(f"{raw.get('__url__', 'shard')}: {error}") from None
            except InputError:
                self.skipped += 1  # e.g. too few points near the query: skip the entry


class _PyRandom:
    """webdataset's shuffle wants a ``random.Random``-like object; this one draws from numpy."""

    def __init__(self, rng: np.random.Generator) -> None:
        self.rng = rng

    def randint(self, a: int, b: int) -> int:
        return int(self.rng.integers(a, b + 1))

    def random(self) -> float:
        return float(self.rng.random())


def collate(samples: list[dict]) -> dict:
    out: dict = {k: torch.from_numpy(np.stack([s[k] for s in samples])) for k in samples[0] if k != "key"}
    out["key"] = [s["key"] for s in samples]
    return out
