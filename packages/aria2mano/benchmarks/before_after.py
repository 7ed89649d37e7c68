"""The report of a before/after benchmark (bench_depth_frame.py, bench_masks_frame.py): the
table, the speed-up of every later row over the first (the baseline), printed and written as
OUT/NAME.md and OUT/NAME.json."""

from __future__ import annotations

import json
import os
import platform
from pathlib import Path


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
