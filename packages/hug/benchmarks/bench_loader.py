"""Loader throughput: training samples per second from an aria2mano dataset.

Reads every entry of the dataset (several epochs when it is small) through ``GraspStream`` and a
torch DataLoader (batch 16), with 0 workers and with 2, and reports steady-state samples per
second and the ratio. Shards are split across workers, so the 2-worker figure needs a dataset
of at least 2 shards (the nox session exports with ``--shard-size 16``). Each sample is decoded
(JPEG/PNG), back-projected, cropped to 0.3 m around the query and subsampled to 4096 points.

    python packages/hug/benchmarks/bench_loader.py DATASET [--epochs 8] [--out out/benchmarks]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

from torch.utils.data import DataLoader, IterableDataset

from hug_grasp.data.stream import GraspStream, StreamParams, collate


class Epochs(IterableDataset):
    """``epochs`` passes over the stream inside one iterator, so that loader workers start once
    (as in a long training run) and the timing measures the steady state."""

    def __init__(self, dataset: Path, epochs: int) -> None:
        self.dataset, self.epochs = dataset, epochs

    def __iter__(self):
        for epoch in range(self.epochs):
            yield from GraspStream(self.dataset, StreamParams(shuffle_buffer=64), epoch=epoch)


def throughput(dataset: Path, workers: int, epochs: int) -> float:
    """Samples per second from the first batch's arrival (worker start-up excluded) to the end."""
    loader = DataLoader(Epochs(dataset, epochs), batch_size=16, num_workers=workers, collate_fn=collate)
    count, start = 0, None
    for batch in loader:
        if start is None:
            start = time.perf_counter()
        else:
            count += len(batch["key"])
    return count / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dataset", type=Path)
    parser.add_argument("--epochs", type=int, default=8)
    parser.add_argument("--out", type=Path, default=Path("out/benchmarks"))
    args = parser.parse_args()
    rows = {w: throughput(args.dataset, w, args.epochs) for w in (0, 2)}
    machine = f"{platform.machine()}, {os.cpu_count()} cores"
    lines = [f"loader on {machine}", "", "| workers | samples/s |", "|---:|---:|"]
    lines += [f"| {w} | {r:.0f} |" for w, r in rows.items()]
    lines += ["", f"2 workers / 0: {rows[2] / rows[0]:.2f}x"]
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "loader.json").write_text(
        json.dumps({"machine": machine, "samples_per_s": rows}, indent=2) + "\n"
    )
    (args.out / "loader.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
