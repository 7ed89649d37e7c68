"""Per-frame cost of the depth and masks stages, from a processed work folder's own records.

Each stage's ``status.json`` holds its wall time (``duration_s``); the frames are what it wrote:
one ``*.depth.png`` per stereo frame in ``depth/slam-front-left/`` and one ``*.mask.png`` per
view frame under ``masks/``. Run after ``aria2mano process`` (the nox session processes the tiny
world just before): it states frames/s, the figure a speed-up is measured against.

    python packages/aria2mano/benchmarks/bench_stages.py WORK [--out out/benchmarks]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
from pathlib import Path

FRAMES = {  # stage -> the files that count its frames, relative to the stage folder
    "depth": "slam-front-left/*.depth.png",
    "masks": "*/*.mask.png",
}


def stage_costs(work: Path) -> dict[str, dict]:
    """stage -> recordings, frames, seconds, s per frame and frames/s over every finished recording."""
    out = {}
    for stage, pattern in FRAMES.items():
        frames = seconds = recordings = 0
        for status in sorted(work.glob(f"*/{stage}/status.json")):
            doc = json.loads(status.read_text())
            if doc.get("state") != "done":
                continue
            recordings += 1
            seconds += float(doc["duration_s"])
            frames += len(list(status.parent.glob(pattern)))
        out[stage] = {
            "recordings": recordings,
            "frames": frames,
            "seconds": round(seconds, 2),
            "s_per_frame": round(seconds / frames, 4) if frames else None,
            "frames_per_s": round(frames / seconds, 2) if seconds else None,
        }
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("work", type=Path)
    parser.add_argument("--out", type=Path, default=Path("out/benchmarks"))
    args = parser.parse_args()
    costs = stage_costs(args.work)
    lines = ["| stage | recordings | frames | s | s/frame | frames/s |", "|---|---:|---:|---:|---:|---:|"]
    for stage, c in costs.items():
        cells = (stage, c["recordings"], c["frames"], c["seconds"], c["s_per_frame"], c["frames_per_s"])
        lines.append("| " + " | ".join(str(x) for x in cells) + " |")
    table = "\n".join(lines)
    print(table)
    args.out.mkdir(parents=True, exist_ok=True)
    machine = {"machine": platform.machine(), "cpus": os.cpu_count(), "python": platform.python_version()}
    (args.out / "stages.json").write_text(json.dumps({"stages": costs, **machine}, indent=2) + "\n")
    (args.out / "stages.md").write_text(table + "\n")


if __name__ == "__main__":
    main()
