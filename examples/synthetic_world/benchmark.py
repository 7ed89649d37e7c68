"""Generation time of the synthetic world: per bench object and per recording frame.

Generates the --tiny world from scratch in a fresh folder (two recordings: one pinhole, one
Fisheye624) and reports the seconds per step, per bench object (objects + assets + bench + oracle
replay) and per recording frame (all three cameras), with the fisheye/pinhole ratio measured in
the same run.

    python examples/synthetic_world/benchmark.py [--out out/benchmarks]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/benchmarks"))
    args = parser.parse_args()
    world = args.out / "work" / "synthetic_world"
    shutil.rmtree(world, ignore_errors=True)
    env = {**os.environ, "MUJOCO_GL": "egl"}
    subprocess.run(
        [sys.executable, str(HERE / "generate.py"), "--tiny", "-o", str(world)], check=True, env=env
    )
    doc = json.loads((world / "world.json").read_text())
    t = doc["timings_s"]
    objects = len(json.loads((world / "bench" / "bench.json").read_text())["objects"])
    bench_s = sum(t[k] for k in ("objects", "assets", "bench", "oracle"))
    rows = []
    for rec in doc["recordings"]:
        gt = json.loads((world / "_gt" / rec / "gt.json").read_text())
        total = t[f"recording {rec}"]
        cfg = gt["config"]
        row = {
            "recording": rec,
            "camera_model": cfg["camera_model"],
            "frames": gt["frames"],
            "seconds": total,
        }
        row.update(
            seconds_per_frame=total / gt["frames"], rgb_size=cfg["rgb_size"], gray_size=cfg["gray_size"]
        )
        rows.append(row)
    per_frame = {r["camera_model"]: r["seconds_per_frame"] for r in rows}
    result = {
        "machine": f"{platform.machine()}, {os.cpu_count()} cores",
        "steps_s": t,
        "objects": objects,
        "bench_seconds_per_object": bench_s / objects,
        "recordings": rows,
        "fisheye_over_pinhole_per_frame": per_frame.get("fisheye624", float("nan"))
        / per_frame.get("pinhole", 1.0),
    }
    lines = [
        f"Tiny world on {result['machine']}: {sum(t.values()):.0f} s in all.",
        "",
        "| what | seconds |",
        "|---|---:|",
        *(f"| {k} | {v:.1f} |" for k, v in t.items()),
        f"| bench, per object ({objects} objects) | {result['bench_seconds_per_object']:.1f} |",
        *(
            f"| recording frame, {r['camera_model']} ({r['frames']} frames) | {r['seconds_per_frame']:.3f} |"
            for r in rows
        ),
        "",
        f"Fisheye624 / pinhole time per frame: {result['fisheye_over_pinhole_per_frame']:.2f}x",
    ]
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "synthetic_world.json").write_text(json.dumps(result, indent=2) + "\n")
    (args.out / "synthetic_world.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
