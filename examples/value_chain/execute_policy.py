"""Which of K ranked samples a robot would execute, and whether it holds: `hug execute`'s choice,
replayed on every benchmark view and scored by `hug sim`.

Input: the K samples of every clicked object, best-ranked first (`hug bench -k 16 --keep 16`),
the same rows retargeted (`hug retarget`) and simulated (`hug sim`, its `records.json`). Per
(view, object), each policy picks one row; its SR is the mean over views of that row's success
(a view where the policy refuses counts as a failure):

- best-ranked: row 0, whatever the robot makes of it;
- reachable: the best-ranked one the hand reaches (every fingertip within 20 mm), as
  `hug execute` chose until 2026-12-22;
- reachable, clear of the support: also at most 5 mm through the support surface estimated
  from the view's depth, exactly as `hug execute` chooses now (`session.choose_grasp`);
- ... clear of the true table: the same with the simulation's own table depth (a perfect
  support estimate), to show what the estimate costs;
- any: the view holds if any of its K samples does (an upper bound no policy reaches).

    python execute_policy.py BENCH --grasps K16/predicted.grasps.npz --robot-grasps R.npz \
        --sim SIM_OUT [--json OUT.json]
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import click
import numpy as np
from tqdm import tqdm

from hug_grasp.data.samples import SampleParams
from hug_grasp.errors import InputError
from hug_grasp.execution.clearance import SupportClearance
from hug_grasp.execution.session import choose_grasp
from hug_grasp.inference.frame import view_inputs
from hug_grasp.inference.support import support_of
from hug_grasp.io.bench import read_bench
from hug_grasp.io.grasps import read_grasps
from hug_grasp.io.rgbd_frame import model_view, read_rgbd_frame
from hug_grasp.io.robot_grasps import read_robot_grasps
from hug_grasp.robots.config import load_robot_hand

POLICIES = (
    "best-ranked",
    "reachable",
    "reachable, clear of the support",
    "... clear of the true table",
    "any",
)


def support_in_world(frame, click: tuple[int, int]) -> tuple[np.ndarray, float] | None:
    """The support plane `hug predict` estimates under ``click`` (``inference/support.py``),
    moved from the camera frame into the world frame of the benchmark's grasps."""
    inputs = view_inputs(model_view(frame, click), SampleParams(random_query=False), 0)
    try:
        n, d = support_of(inputs["query"].astype(np.float64), inputs["points"].astype(np.float64), 0)
    except InputError:
        return None
    R, t = frame.T_world_camera[:3, :3], frame.T_world_camera[:3, 3]
    return R @ n, d + float((R @ n) @ t)


@click.command()
@click.argument("bench", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--grasps", "grasps_file", type=click.Path(exists=True, path_type=Path), required=True)
@click.option("--robot-grasps", "robot_file", type=click.Path(exists=True, path_type=Path), required=True)
@click.option(
    "--sim", "sim_dir", type=click.Path(exists=True, file_okay=False, path_type=Path), required=True
)
@click.option("--json", "json_out", type=click.Path(path_type=Path), default=None)
def main(bench: Path, grasps_file: Path, robot_file: Path, sim_dir: Path, json_out: Path | None) -> None:
    grasps, robot = read_grasps(grasps_file), read_robot_grasps(robot_file)
    records = {r["grasp"]: r for r in json.loads((sim_dir / "records.json").read_text())["grasps"]}
    if len(grasps) != len(robot) or grasps.view_id is None:
        raise click.UsageError("--grasps and --robot-grasps: expected the same rows, with view_id")
    clearance = SupportClearance(load_robot_hand(robot.robot))
    clicks = {
        (v["file"], name): tuple(c) for v in read_bench(bench)["views"] for name, c in v["clicks"].items()
    }
    pairs: dict[tuple[str, str], list[int]] = {}
    for k in range(len(grasps)):
        if k in records:  # rows of the simulated split
            pairs.setdefault((str(grasps.view_id[k]), str(grasps.object_id[k])), []).append(k)
    held = {p: [] for p in POLICIES}
    frames: dict[str, object] = {}
    for (file, name), rows in tqdm(pairs.items(), desc="views"):
        frame = frames.setdefault(file, read_rgbd_frame(bench / file))
        part = replace(
            robot,
            q=robot.q[rows],
            T_robot=robot.T_robot[rows],
            tip_error_m=robot.tip_error_m[rows],
            reachable=robot.reachable[rows],
        )
        success = np.array([records[k]["success"] for k in rows], bool)
        plane = support_in_world(frame, clicks[(file, name)])
        estimated = None if plane is None else clearance.depths_m(part, *plane)
        true = np.array([records[k].get("table_penetration_m", 0.0) for k in rows])
        for policy, depth in (
            ("reachable", None),
            ("reachable, clear of the support", estimated),
            ("... clear of the true table", true),
        ):
            try:
                held[policy].append(bool(success[choose_grasp(part, False, depth)]))
            except InputError:  # refused: nothing is executed
                held[policy].append(False)
        held["best-ranked"].append(bool(success[0]))
        held["any"].append(bool(success.any()))
    table = {}
    for policy, values in held.items():
        x = np.array(values, float)
        table[policy] = {"sr": 100 * x.mean(), "se": 100 * x.std(ddof=1) / np.sqrt(len(x)), "views": len(x)}
        click.echo(f"{robot.robot:8s} {policy:34s} {table[policy]['sr']:5.1f} ± {table[policy]['se']:.1f} % "
                   f"over {len(x)} views")  # fmt: skip
    if json_out is not None:
        json_out.write_text(json.dumps({"robot": robot.robot, "policies": table}, indent=2) + "\n")


if __name__ == "__main__":
    main()
