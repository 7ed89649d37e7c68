"""The report of a before/after benchmark (bench_depth_frame.py, bench_masks_frame.py): the
table, the speed-up of the second row over the first, printed and written as OUT/NAME.md and
OUT/NAME.json."""

from __future__ import annotations

import json
import os
import platform
from pathlib import Path


def write_before_after(out: Path, name: str, table: list[str], rows: list[dict]) -> None:
    """``table``: markdown lines; ``rows``: the baseline's and the new run's, with ``s_per_frame``."""
    speedup = rows[0]["s_per_frame"] / rows[1]["s_per_frame"]
    text = "\n".join([*table, f"\nspeed-up: {speedup:.1f}x ({platform.machine()}, {os.cpu_count()} cores)"])
    print(text)
    out.mkdir(parents=True, exist_ok=True)
    (out / f"{name}.md").write_text(text + "\n")
    (out / f"{name}.json").write_text(
        json.dumps({"rows": rows, "speedup": round(speedup, 2)}, indent=2) + "\n"
    )
