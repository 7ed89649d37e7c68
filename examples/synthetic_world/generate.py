"""Generate the synthetic world: a procedural HUG-Bench and Aria-style grasp recordings.

    python examples/synthetic_world/generate.py -o world            # experiment size
    python examples/synthetic_world/generate.py -o world --tiny     # the small world tests use
    python examples/synthetic_world/generate.py -o train --train-for world --preset experiment

Steps (each skipped when its output exists, so an interrupted run resumes):
  1. hand.npz                  aria2mano hand export (the shipped surrogate unless MANO_DIR is set)
  2. objects/ assets/ bench/   aria2mesh objects synth, build, bench build (views + oracle grasps)
  3. oracle/                   aria2mesh bench oracle: the oracle replayed under the protocol
  4. recordings/<id>/          extracted recordings (docs/formats.md §4), one per chosen object
     _gt/<id>/                 their ground truth (docs/formats.md §4a), never read by the pipeline
A training world (--train-for) has no oracle step and keeps its objects' grasps in grasps/
(a hug.bench folder never scored on); its objects are checked disjoint from the benchmark's.
world.json lists what was made, with the seed and the time each step took.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, replace
from functools import partial
from pathlib import Path

import click
from tqdm import tqdm

os.environ.setdefault("MUJOCO_GL", "egl")


@dataclass(frozen=True)
class Preset:
    per_cell: int  # objects per category x size cell
    limit: int | None  # at most this many objects
    recordings: int  # benchmark worlds: recordings in all; training worlds: recordings per object
    look_s: float
    rgb_size: tuple[int, int]
    gray_size: tuple[int, int]


PRESETS = {
    # 90 objects (5 categories x 3 sizes x 6; 4 val + 2 test per cell) in 18 scenes of 5.
    "default": Preset(6, None, 18, 20.0, (1008, 756), (512, 512)),
    # 45 objects (2 val + 1 test per cell) in 9 scenes, a short recording of each: the value
    # chain's benchmark and its pipeline oracle (docs/results.md).
    "experiment": Preset(3, None, 45, 4.0, (448, 336), (320, 320)),
    # 10 objects in 2 scenes and two short recordings, one per camera model.
    "tiny": Preset(1, 10, 2, 4.0, (448, 336), (320, 320)),
}

# Training worlds (--train-for): objects that are not the benchmark's, several recordings each.
TRAIN_PRESETS = {
    # 60 objects (4 per cell), 2 recordings each.
    "experiment": Preset(4, None, 2, 4.0, (448, 336), (320, 320)),
    # 5 objects (one per category), 1 recording each: the smallest training world (tests).
    "tiny": Preset(1, 5, 1, 4.0, (448, 336), (320, 320)),
}
TRAIN_SEED_OFFSET = 1000  # training objects come from other seeds than any benchmark's
TRAIN_STRETCH = 0.2  # and other proportions (aria2mesh objects synth --stretch)
MIN_CHAMFER_MM = 2.0  # no training object this close to a benchmark object
# Head viewpoints of training recordings (distance to the target, elevation above the table,
# azimuth from the side the hand comes from), drawn uniformly per recording. They cover the
# benchmark's cameras (0.75 m, 45 deg, any azimuth) and a robot's head camera (0.5-0.9 m,
# 35-65 deg); a benchmark world's own recordings keep the wearer's 0.54 m, 45 deg, 0 deg.
TRAIN_VIEWPOINTS = {"distance_m": (0.45, 0.9), "elevation_deg": (30.0, 65.0), "azimuth_deg": (-60.0, 60.0)}


def _cli(name: str, *args: str) -> str:
    """Run one of the packages' commands; returns its standard output."""
    exe = Path(sys.executable).parent / name
    cmd = [str(exe) if exe.exists() else name, *args]
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        tail = out.stderr.strip().splitlines()[-1:] or ["(no output)"]
        raise click.ClickException(f"{' '.join(cmd[:3])} failed: {tail[0]}")
    return out.stdout


def objects_args(values: Preset, seed: int, train_for: Path | None) -> list[str]:
    """Arguments of ``aria2mesh objects synth`` for a world: a training world's objects come from
    other seeds and proportions, and are drawn again until none is within MIN_CHAMFER_MM of a
    benchmark object."""
    args = ["--per-cell", str(values.per_cell)] + (["--limit", str(values.limit)] if values.limit else [])
    if train_for is None:
        return [*args, "--seed", str(seed)]
    return [
        *args,
        "--seed",
        str(seed + TRAIN_SEED_OFFSET),
        "--avoid",
        str(train_for / "objects"),
        "--min-chamfer-mm",
        str(MIN_CHAMFER_MM),
        "--stretch",
        str(TRAIN_STRETCH),
        "--prefix",
        "train_",
    ]


def _step(timings: dict, name: str, done: bool, fn) -> None:
    if done:
        click.echo(f"[skip] {name}")
        return
    click.echo(f"[run ] {name}")
    t = time.perf_counter()
    fn()
    timings[name] = round(time.perf_counter() - t, 2)


@dataclass(frozen=True)
class RecordingJob:
    scene: str
    target: str
    grasp_rank: int  # which of the target's oracle grasps (by clearance from the other objects)
    cfg: object  # RecordingConfig
    rec_id: str


def _record(job: RecordingJob, bench: Path, output: Path) -> tuple[str, float]:
    from recording import make_recording

    t = time.perf_counter()
    make_recording(
        bench,
        job.scene,
        job.target,
        output / "recordings",
        output / "_gt",
        job.cfg,
        grasp_rank=job.grasp_rank,
        rec_id=job.rec_id,
    )
    return job.rec_id, round(time.perf_counter() - t, 2)


def _parse_shard(shard: str | None) -> tuple[int, int]:
    if shard is None:
        return 0, 1
    try:
        i, n = (int(x) for x in shard.split("/"))
    except ValueError:
        raise click.BadParameter(f"expected i/n, got {shard!r}", param_hint="--shard") from None
    if not 0 <= i < n:
        raise click.BadParameter(f"expected 0 <= i < n, got {shard!r}", param_hint="--shard")
    return i, n


@click.command(context_settings={"help_option_names": ["-h", "--help"]})
@click.option("-o", "--output", type=click.Path(path_type=Path), required=True, help="World folder.")
@click.option(
    "--preset",
    type=click.Choice(sorted(PRESETS)),
    default="default",
    show_default=True,
    help="Size of the world (see the example's README).",
)
@click.option("--tiny", is_flag=True, help="Same as --preset tiny (about 3 min on 2 cores).")
@click.option(
    "--train-for",
    type=click.Path(exists=True, file_okay=False, path_type=Path),
    default=None,
    help="Make a training world for this benchmark world instead: objects disjoint from its "
    "objects (checked), several recordings of each, viewpoints covering its cameras.",
)
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--recordings", type=click.IntRange(0), default=None, help="Override the preset's count.")
@click.option(
    "--per-cell",
    type=click.IntRange(1),
    default=None,
    help="Override the preset's objects per category x size cell (a training world: more distinct "
    "objects; each is still checked against the benchmark's).",
)
@click.option(
    "--oracle-count",
    type=click.IntRange(1),
    default=None,
    help="Physics-verified grasps kept per object (aria2mesh bench build --oracle-count; default its 10). "
    "A training world's grasps are what its recordings replay and what synthetic pairs pair with.",
)
@click.option(
    "--camera-model",
    type=click.Choice(["fisheye624", "pinhole", "both"]),
    default=None,
    help="Calibration model of the recordings; 'both' alternates [default: both; a training world: "
    "pinhole, as Fisheye624 frames cost 1.6x to render and the pipeline undistorts both alike].",
)
@click.option("--fps", type=float, default=10.0, show_default=True)
@click.option("--workers", type=click.IntRange(1), default=2, show_default=True)
@click.option("--shard", default=None, metavar="i/n", help="Render only recordings with index % n == i.")
def main(
    output: Path,
    preset: str,
    tiny: bool,
    train_for: Path | None,
    seed: int,
    recordings: int | None,
    per_cell: int | None,
    oracle_count: int | None,
    camera_model: str | None,
    fps: float,
    workers: int,
    shard: str | None,
) -> None:
    """Make the synthetic world every end-to-end test and experiment runs in.

    A benchmark world (the default) holds a HUG-Bench and recordings of its objects; a training
    world (--train-for WORLD) holds recordings of other objects only. Every step is skipped when
    its output exists, so an interrupted run resumes; --shard splits the recordings over machines.
    """
    from recording import RecordingConfig

    name = "tiny" if tiny else preset
    train = train_for is not None
    camera_model = camera_model or ("pinhole" if train else "both")
    values = (TRAIN_PRESETS if train else PRESETS).get(name)
    if values is None:
        raise click.BadParameter(
            f"no training preset {name!r}; choose {', '.join(TRAIN_PRESETS)}", param_hint="--preset"
        )
    if recordings is not None:
        values = replace(values, recordings=recordings)
    if per_cell is not None:
        values = replace(values, per_cell=per_cell)
    shard_i, shard_n = _parse_shard(shard)
    output.mkdir(parents=True, exist_ok=True)
    timings: dict[str, float] = {}
    hand = output / "hand.npz"
    _step(timings, "hand", hand.exists(), lambda: _cli("aria2mano", "hand", "export", "-o", str(hand)))
    synth_out: list[str] = []
    _step(
        timings,
        "objects",
        (output / "objects").exists(),
        lambda: synth_out.append(
            _cli(
                "aria2mesh",
                "objects",
                "synth",
                "-o",
                str(output / "objects"),
                *objects_args(values, seed, train_for),
            )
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
    # A training world's "bench" is only where its recordings take scene layouts and
    # physics-verified grasps from; nothing is ever scored on it.
    bench = output / ("grasps" if train else "bench")
    _step(
        timings,
        "grasps" if train else "bench",
        (bench / "bench.json").exists(),
        lambda: _cli(
            "aria2mesh",
            "bench",
            "build",
            str(output / "assets"),
            "--mano",
            str(hand),
            "-o",
            str(bench),
            "--split-seed",
            str(seed),
            "--workers",
            str(workers),
            *(["--oracle-count", str(oracle_count)] if oracle_count else []),
        ),
    )
    if not train:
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

    jobs = _recording_jobs(bench, values, train, seed, fps, camera_model, RecordingConfig)
    todo = [j for k, j in enumerate(jobs) if k % shard_n == shard_i]
    todo = [j for j in todo if not (output / "_gt" / j.rec_id / "gt.json").exists()]
    click.echo(f"[run ] {len(todo)} recordings ({len(jobs) - len(todo)} done or in other shards)")
    work = partial(_record, bench=bench, output=output)
    if workers > 1 and len(todo) > 1:
        with ProcessPoolExecutor(workers) as pool:
            done = pool.map(work, todo)
            for rec_id, seconds in tqdm(done, total=len(todo), desc="recordings", unit="rec"):
                timings[f"recording {rec_id}"] = seconds
    else:
        for job in tqdm(todo, desc="recordings", unit="rec"):
            rec_id, seconds = work(job)
            timings[f"recording {rec_id}"] = seconds
    made = [j.rec_id for j in jobs if (output / "_gt" / j.rec_id / "gt.json").exists()]
    world = {
        "format": "hug.synthetic_world",
        "version": 1,
        "role": "train" if train else "bench",
        "preset": name,
        "seed": seed,
        "preset_values": asdict(values),
        "oracle_count": oracle_count or 10,
        "recordings": made,
        "bench": None if train else "bench",
        "grasps": "grasps" if train else None,
        "oracle_results": None if train else "oracle/results.json",
        "hand": "hand.npz",
        "timings_s": timings,
    }
    if train:
        world["train_for"] = str(train_for.resolve())
        previous = output / "world.json"
        disjoint = {
            "min_chamfer_mm": MIN_CHAMFER_MM,
            "seed_offset": TRAIN_SEED_OFFSET,
            "stretch": TRAIN_STRETCH,
        }
        found = re.search(r"nearest avoided object \(of (\d+)\): ([\d.]+) mm", "".join(synth_out))
        if found:
            disjoint |= {"avoided_objects": int(found[1]), "nearest_chamfer_mm": float(found[2])}
        elif previous.exists():  # objects made in an earlier run
            disjoint = json.loads(previous.read_text()).get("disjoint", disjoint)
        world["disjoint"] = disjoint
        world["viewpoints"] = {k: list(v) for k, v in TRAIN_VIEWPOINTS.items()}
    previous = output / "world.json"
    if previous.exists():  # keep the timings of steps skipped this time
        world["timings_s"] = {**json.loads(previous.read_text()).get("timings_s", {}), **timings}
    tmp = output / ".world.json.tmp"
    tmp.write_text(json.dumps(world, indent=2) + "\n")
    tmp.replace(previous)
    objects = json.loads((bench / "bench.json").read_text())["objects"]
    click.echo(f"world ready in {output}: {len(objects)} objects, {len(made)} of {len(jobs)} recordings")


def _recording_jobs(
    bench: Path, values: Preset, train: bool, seed: int, fps: float, camera_model: str, config
) -> list[RecordingJob]:
    """Every recording of the world, in a fixed order (shards and resumption rely on it).

    A benchmark world records ``values.recordings`` targets, scene after scene; a training world
    records every object ``values.recordings`` times, each time with another of its grasps and
    a viewpoint drawn from ``TRAIN_VIEWPOINTS``."""
    import numpy as np

    doc = json.loads((bench / "bench.json").read_text())
    grasped = set(_oracle_objects(bench))
    scenes = sorted({o["scene"] for o in doc["objects"]})
    members = {
        s: [o["name"] for o in doc["objects"] if o["scene"] == s and o["name"] in grasped] for s in scenes
    }
    if train:
        picks = [(s, t, r) for r in range(values.recordings) for s in scenes for t in members[s]]
    else:
        picks = []
        for r in range(values.recordings):
            scene = scenes[r % len(scenes)]
            if members[scene]:
                picks.append((scene, members[scene][(r // len(scenes)) % len(members[scene])], 0))
    jobs = []
    for k, (scene, target, rank) in enumerate(picks):
        model = camera_model if camera_model != "both" else ("pinhole", "fisheye624")[k % 2]
        view = {}
        if train:
            rng = np.random.default_rng([seed, k])
            d, el, az = (rng.uniform(*TRAIN_VIEWPOINTS[key]) for key in TRAIN_VIEWPOINTS)
            view = {"head_distance_m": d, "head_elevation_deg": el, "head_azimuth_deg": az}
        cfg = config(
            fps=fps,
            look_s=values.look_s,
            camera_model=model,
            rgb_size=values.rgb_size,
            gray_size=values.gray_size,
            seed=seed + k,
            **view,
        )
        rec_id = f"syn_{scene}_{target}" + (f"_r{rank}" if train else "")
        jobs.append(RecordingJob(scene, target, rank, cfg, rec_id.replace(".", "-")))
    return jobs


def _oracle_objects(bench: Path) -> list[str]:
    import numpy as np

    with np.load(bench / "oracle.grasps.npz") as z:
        return sorted(set(z["object_id"].tolist()))


if __name__ == "__main__":
    main()
