"""Loader throughput: training samples per second from an aria2mano dataset.

Reads every entry of the dataset (several epochs when it is small) through ``GraspStream`` and a
torch DataLoader (batch 16), with 0 workers and with 2, and reports samples per second and the
ratio. Each sample is decoded (JPEG/PNG), back-projected, cropped to 0.3 m around the query and
subsampled to 4096 points.

    python packages/hug/benchmarks/bench_loader.py DATASET [--epochs 4] [--out out/benchmarks]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

from torch.utils.data import DataLoader

from hug.data.stream import GraspStream, StreamParams, collate


def throughput(dataset: Path, workers: int, epochs: int) -> float:
    count, start = 0, time.perf_counter()
    for epoch in range(epochs):
        stream = GraspStream(dataset, StreamParams(shuffle_buffer=64), epoch=epoch)
        loader = DataLoader(stream, batch_size=16, num_workers=workers, collate_fn=collate,
                            persistent_workers=False)  # fmt: skip
        count += sum(len(b["key"]) for b in loader)
    return count / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dataset", type=Path)
    parser.add_argument("--epochs", type=int, default=4)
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
