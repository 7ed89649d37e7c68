"""What the before/after benchmarks (bench_depth_frame.py, bench_masks_frame.py) share: timing a
frame's work, on one thread or several, and the report (the table, the speed-up of every later
row over the first, the baseline), printed and written as OUT/NAME.md and OUT/NAME.json."""

from __future__ import annotations

import json
import os
import platform
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from aria2mano.pipeline.threads import map_in_threads


def seconds_per_frame(frame: Callable[[int], object], frames: int, threads: int = 1) -> float:
    """``frame(k)`` timed after one warm-up call: the median over ``frames`` calls on one thread,
    or the wall time over ``frames × threads`` calls on ``threads`` threads (as the stages run
    them), per frame."""
    frame(0)
    if threads > 1:
        start = time.perf_counter()
        map_in_threads(frame, range(frames * threads), threads)
        return (time.perf_counter() - start) / (frames * threads)
    seconds = []
    for k in range(frames):
        start = time.perf_counter()
        frame(k)
        seconds.append(time.perf_counter() - start)
    return float(np.median(seconds))


def write_before_after(out: Path, name: str, table: list[str], rows: list[dict]) -> None:
    """``table``: markdown lines; ``rows``: the baseline's first, each with ``config`` and
    ``s_per_frame`` (wall seconds per frame: on several threads, the wall time over the frames)."""
    base = rows[0]["s_per_frame"]
    speedups = {r["config"]: round(base / r["s_per_frame"], 2) for r in rows[1:]}
    machine = f"{platform.machine()}, {os.cpu_count()} cores"
    said = ", ".join(f"{config} {x:.1f}x" for config, x in speedups.items())
    text = "\n".join([*table, f"\nspeed-up over {rows[0]['config']}: {said} ({machine})"])
    print(text)
    out.mkdir(parents=True, exist_ok=True)
    (out / f"{name}.md").write_text(text + "\n")
    (out / f"{name}.json").write_text(json.dumps({"rows": rows, "speedups": speedups}, indent=2) + "\n")
