"""Generate the synthetic world: a procedural HUG-Bench and Aria-style grasp recordings.

    python examples/synthetic_world/generate.py -o world            # experiment size
    python examples/synthetic_world/generate.py -o world --tiny     # the small world tests use

Steps (each skipped when its output exists, so an interrupted run resumes):
  1. hand.npz                  aria2mano hand export (the shipped surrogate unless MANO_DIR is set)
  2. objects/ assets/ bench/   aria2mesh objects synth, build, bench build (views + oracle grasps)
  3. oracle/                   aria2mesh bench oracle: the oracle replayed under the protocol
  4. recordings/<id>/          extracted recordings (docs/formats.md §4), one per chosen object
     _gt/<id>/                 their ground truth (docs/formats.md §4a), never read by the pipeline
world.json lists what was made, with the seed and the time each step took.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import click

os.environ.setdefault("MUJOCO_GL", "egl")


@dataclass(frozen=True)
class Preset:
    per_cell: int  # objects per category x size cell
    limit: int | None  # at most this many objects
    recordings: int
    look_s: float
    rgb_size: tuple[int, int]
    gray_size: tuple[int, int]


PRESETS = {
    # 90 objects (5 categories x 3 sizes x 6; 4 val + 2 test per cell) in 18 scenes of 5.
    "default": Preset(6, None, 18, 20.0, (1008, 756), (512, 512)),
    # 10 objects in 2 scenes and two short recordings, one per camera model.
    "tiny": Preset(1, 10, 2, 4.0, (448, 336), (320, 320)),
}


def _cli(name: str, *args: str) -> None:
    exe = Path(sys.executable).parent / name
    cmd = [str(exe) if exe.exists() else name, *args]
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        tail = out.stderr.strip().splitlines()[-1:] or ["(no output)"]
        raise click.ClickException(f"{' '.join(cmd[:3])} failed: {tail[0]}")


def _step(timings: dict, name: str, done: bool, fn) -> None:
    if done:
        click.echo(f"[skip] {name}")
        return
    click.echo(f"[run ] {name}")
    t = time.perf_counter()
    fn()
    timings[name] = round(time.perf_counter() - t, 2)


@click.command(context_settings={"help_option_names": ["-h", "--help"]})
@click.option("-o", "--output", type=click.Path(path_type=Path), required=True, help="World folder.")
@click.option("--tiny", is_flag=True, help="10 objects and 2 short recordings (about 3 min on 2 cores).")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--recordings", type=click.IntRange(0), default=None, help="Override the preset's count.")
@click.option(
    "--camera-model",
    type=click.Choice(["fisheye624", "pinhole", "both"]),
    default="both",
    show_default=True,
    help="Calibration model of the recordings; 'both' alternates.",
)
@click.option("--fps", type=float, default=10.0, show_default=True)
@click.option("--workers", type=click.IntRange(1), default=2, show_default=True)
def main(
    output: Path, tiny: bool, seed: int, recordings: int | None, camera_model: str, fps: float, workers: int
) -> None:
    """Make the synthetic world every end-to-end test and experiment runs in."""
    from recording import RecordingConfig, make_recording

    preset = PRESETS["tiny" if tiny else "default"]
    if recordings is not None:
        preset = replace(preset, recordings=recordings)
    output.mkdir(parents=True, exist_ok=True)
    timings: dict[str, float] = {}
    hand = output / "hand.npz"
    _step(timings, "hand", hand.exists(), lambda: _cli("aria2mano", "hand", "export", "-o", str(hand)))
    limit = ["--limit", str(preset.limit)] if preset.limit else []
    _step(
        timings,
        "objects",
        (output / "objects").exists(),
        lambda: _cli(
            "aria2mesh",
            "objects",
            "synth",
            "-o",
            str(output / "objects"),
            "--per-cell",
            str(preset.per_cell),
            "--seed",
            str(seed),
            *limit,
        ),
    )
    _step(
        timings,
        "assets",
        (output / "assets").exists(),
        lambda: _cli(
            "aria2mesh",
            "build",
            str(output / "objects"),
            "-o",
            str(output / "assets"),
            "--workers",
            str(workers),
        ),
    )
    bench = output / "bench"
    _step(
        timings,
        "bench",
        (bench / "bench.json").exists(),
        lambda: _cli(
            "aria2mesh",
            "bench",
            "build",
            str(output / "assets"),
            "--hand",
            str(hand),
            "-o",
            str(bench),
            "--split-seed",
            str(seed),
            "--workers",
            str(workers),
        ),
    )
    _step(
        timings,
        "oracle",
        (output / "oracle" / "results.json").exists(),
        lambda: _cli(
            "aria2mesh",
            "bench",
            "oracle",
            "--bench",
            str(bench),
            "-o",
            str(output / "oracle"),
            "--workers",
            str(workers),
        ),
    )

    doc = json.loads((bench / "bench.json").read_text())
    oracle_objects = set(_oracle_objects(bench))
    scenes = sorted({o["scene"] for o in doc["objects"]})
    made = []
    for r in range(preset.recordings):
        scene = scenes[r % len(scenes)]
        members = [o["name"] for o in doc["objects"] if o["scene"] == scene and o["name"] in oracle_objects]
        if not members:
            continue
        target = members[(r // len(scenes)) % len(members)]
        model = camera_model if camera_model != "both" else ("pinhole", "fisheye624")[r % 2]
        cfg = RecordingConfig(
            fps=fps,
            look_s=preset.look_s,
            camera_model=model,
            rgb_size=preset.rgb_size,
            gray_size=preset.gray_size,
            seed=seed + r,
        )
        rec_id = f"syn_{scene}_{target}"
        gt = output / "_gt" / rec_id / "gt.json"
        _step(
            timings,
            f"recording {rec_id}",
            gt.exists(),
            lambda s=scene, t=target, c=cfg: make_recording(
                bench, s, t, output / "recordings", output / "_gt", c
            ),
        )
        made.append(rec_id)
    world = {
        "format": "hug.synthetic_world",
        "version": 1,
        "preset": "tiny" if tiny else "default",
        "seed": seed,
        "preset_values": asdict(preset),
        "recordings": made,
        "bench": "bench",
        "oracle_results": "oracle/results.json",
        "hand": "hand.npz",
        "timings_s": timings,
    }
    previous = output / "world.json"
    if previous.exists():  # keep the timings of steps skipped this time
        world["timings_s"] = {**json.loads(previous.read_text()).get("timings_s", {}), **timings}
    tmp = output / ".world.json.tmp"
    tmp.write_text(json.dumps(world, indent=2) + "\n")
    tmp.replace(previous)
    click.echo(f"world ready in {output}: {len(doc['objects'])} bench objects, {len(made)} recordings")


def _oracle_objects(bench: Path) -> list[str]:
    import numpy as np

    with np.load(bench / "oracle.grasps.npz") as z:
        return sorted(set(z["object_id"].tolist()))


if __name__ == "__main__":
    main()
