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
- ... and holds on the observed object: of those clear of the estimated support, the first that
  lifts the object as the view sees it in simulation (`execution/verify.py`), else the first
  of them, as `hug execute --as-retargeted` chooses (since 2026-12-22, later; `--no-verify`
  skips it);
- ... each cleared out of the observed object first: the same, each candidate's pose first
  cleared to 4 mm in the estimate and 5 mm in its support (`execution/clear.py`), as `hug
  execute` chooses since 2026-12-23; the chosen cleared plan then runs on the true object here
  (the others' outcomes come from `hug sim`'s records, of the grasps as retargeted);
- ... or else moved until one holds: the same, and when no candidate lifts the estimate, each
  candidate's first ``--search`` moves (`execution/moves.py`) tried on it in turn, best-ranked
  first, as `hug execute --search N` chooses; the moved, cleared plan runs on the true object;
- any: the view holds if any of its K samples does (an upper bound no policy reaches).

Next to each SR, the strict SR: the chosen grasp holds *and* its planned pose keeps the hand
within 5 mm of the table top (the simulation's `table_penetration_m`). A plan deeper than
that holds in simulation only because the table pushes the hand up; an arm would drive into
the table. Then the strictest: also within the protocol's `max_penetration_m` (10 mm) of the
object (`object_penetration_m`; the MANO hand's strict SR asks the same of its grasps), where
an arm would shove the object instead. Also: the views where the policy refuses, and the
chosen rows planned into the table.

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

from hug_grasp.cli.options import search_option
from hug_grasp.data.samples import SampleParams
from hug_grasp.errors import InputError
from hug_grasp.execution.clear import ESTIMATE_OBJECT_M
from hug_grasp.execution.clearance import MAX_DEPTH_M, SupportClearance
from hug_grasp.execution.grasp_sim import RobotGraspSim, SimProtocol
from hug_grasp.execution.plan import PlanLimits, closing_targets, plan_grasp
from hug_grasp.execution.session import choose_grasp
from hug_grasp.execution.verify import GraspVerifier
from hug_grasp.io.bench import read_bench
from hug_grasp.io.grasps import read_grasps
from hug_grasp.io.rgbd_frame import model_view, read_rgbd_frame
from hug_grasp.io.robot_grasps import read_robot_grasps
from hug_grasp.perception.observed_object import observe_object
from hug_grasp.perception.support import observe_support
from hug_grasp.prediction.frame import view_inputs
from hug_grasp.robots.config import load_robot_hand

VERIFIED, CLEARED = "... and holds on the observed object", "... each cleared out of it first"
SEARCHED = "... or else moved until one holds"
POLICIES = (
    "best-ranked",
    "reachable",
    "reachable, clear of the support",
    "... clear of the true table",
    VERIFIED,
    CLEARED,
    SEARCHED,
    "any",
)


def observed(frame, click: tuple[int, int]):
    """What `hug predict` sees under ``click``: the support plane (``perception/support.py``) and
    the object's points off it, camera frame; (None, None) when it finds no support or object."""
    inputs = view_inputs(model_view(frame, click), SampleParams(random_query=False), 0)
    return observe_support(*(inputs[key].astype(np.float64) for key in ("query", "points")), 0)


def in_world(frame, support: tuple[np.ndarray, float]) -> tuple[np.ndarray, float]:
    """A camera-frame plane (n, d) in the world frame of the benchmark's grasps."""
    n, d = support
    R, t = frame.T_world_camera[:3, :3], frame.T_world_camera[:3, 3]
    return R @ n, d + float((R @ n) @ t)


REFUSED = (False, False, True, False, False)  # nothing is executed


def outcome(success: np.ndarray, depth_m: np.ndarray, off_object: np.ndarray, row: int) -> tuple[bool, ...]:
    """(holds, holds with the plan clear of the table, refused, planned into the table, holds
    with the plan clear of the table and of the object) of ``row``."""
    deep = bool(depth_m[row] > MAX_DEPTH_M)
    held = bool(success[row])
    return held, held and not deep, False, deep, held and not deep and bool(off_object[row])


class TrueObjects:
    """The benchmark's objects in simulation, one each when first asked for, to run a cleared
    plan on the true object as `hug sim` would (its frame: T_sim_object · T_world_object⁻¹)."""

    def __init__(self, bench: Path, config, protocol: SimProtocol) -> None:
        self.objects = {o["name"]: o for o in read_bench(bench)["objects"]}
        self.config, self.protocol, self.sims = config, protocol, {}

    def run(self, name: str, executed, world, row: int):
        """``executed`` (camera frame, the frame's ``T_world_camera``): row ``row`` cleared (and
        moved); ``world``: the same rows as retargeted, bench world frame."""
        info = self.objects[name]
        if name not in self.sims:
            self.sims[name] = RobotGraspSim(Path(info["asset"]) / "object.xml", self.config, self.protocol)
        sim = self.sims[name]
        T = sim.object_rest_pose @ np.linalg.inv(np.asarray(info["T_world_object"], np.float64))
        T_world = np.asarray(executed.T_world_camera) @ executed.T_robot[row]
        moved = replace(world, T_robot=T @ world.T_robot, T_pregrasp=T @ world.T_pregrasp, q=world.q.copy())
        moved.T_robot[row], moved.q[row] = T @ T_world, executed.q[row]
        moved.T_pregrasp[row] = T @ np.asarray(executed.T_world_camera) @ executed.T_pregrasp[row]
        q_close = closing_targets(world.q[row], world.q_pregrasp[row], self.config)
        return sim.run(plan_grasp(moved, row, self.config, PlanLimits(lift_m=self.protocol.lift_m), q_close))


@click.command()
@click.argument("bench", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--grasps", "grasps_file", type=click.Path(exists=True, path_type=Path), required=True)
@click.option("--robot-grasps", "robot_file", type=click.Path(exists=True, path_type=Path), required=True)
@click.option(
    "--sim", "sim_dir", type=click.Path(exists=True, file_okay=False, path_type=Path), required=True
)
@click.option("--json", "json_out", type=click.Path(path_type=Path), default=None)
@click.option("--verify/--no-verify", default=True, help="Score the policy that simulates first (slow).")
@search_option(
    "The moves `hug execute --search N` tries when no candidate lifts the estimate (0: not scored).",
    default=16,
)
def main(
    bench: Path,
    grasps_file: Path,
    robot_file: Path,
    sim_dir: Path,
    json_out: Path | None,
    verify: bool,
    search: int,
) -> None:
    grasps, robot = read_grasps(grasps_file), read_robot_grasps(robot_file)
    records = {r["grasp"]: r for r in json.loads((sim_dir / "records.json").read_text())["grasps"]}
    if len(grasps) != len(robot) or grasps.view_id is None:
        raise click.UsageError("--grasps and --robot-grasps: expected the same rows, with view_id")
    config = load_robot_hand(robot.robot)
    clearance = SupportClearance(config)
    protocol = SimProtocol.from_bench(read_bench(bench).get("protocol", {}))
    max_inside_m = protocol.max_penetration_m
    true_objects = TrueObjects(bench, config, protocol)
    clicks = {
        (v["file"], name): tuple(c) for v in read_bench(bench)["views"] for name, c in v["clicks"].items()
    }
    pairs: dict[tuple[str, str], list[int]] = {}
    for k in range(len(grasps)):
        if k in records:  # rows of the simulated split
            pairs.setdefault((str(grasps.view_id[k]), str(grasps.object_id[k])), []).append(k)
    held = {p: [] for p in POLICIES}  # per view: outcome()'s five
    frames: dict[str, object] = {}
    for (file, name), rows in tqdm(pairs.items(), desc="views"):
        frame = frames.setdefault(file, read_rgbd_frame(bench / file))
        part = robot.select(rows)
        success = np.array([records[k]["success"] for k in rows], bool)
        support, points = observed(frame, clicks[(file, name)])
        estimated = None if support is None else clearance.depths_m(part, *in_world(frame, support))
        true = np.array([records[k].get("table_penetration_m", 0.0) for k in rows])
        inside = np.array([records[k].get("object_penetration_m", 0.0) for k in rows]) <= max_inside_m
        for policy, depth in (
            ("reachable", None),
            ("reachable, clear of the support", estimated),
            ("... clear of the true table", true),
        ):
            try:
                held[policy].append(
                    outcome(success, true, inside, choose_grasp(part, force=False, support_depth_m=depth))
                )
            except InputError:  # refused: nothing is executed
                held[policy].append(REFUSED)
        if verify:
            T_camera_world = np.linalg.inv(frame.T_world_camera)
            in_camera = replace(
                part,
                T_robot=T_camera_world @ part.T_robot,
                T_pregrasp=T_camera_world @ part.T_pregrasp,
                frame="camera",
                T_world_camera=frame.T_world_camera,
            )
            verifiers: dict[float | None, GraspVerifier] = {}  # one per clearing: its sims reused
            for policy, clear_m, searching in (
                (VERIFIED, None, False),
                (CLEARED, ESTIMATE_OBJECT_M, False),
                (SEARCHED, ESTIMATE_OBJECT_M, True),
            ):
                if searching and not search:
                    continue
                verifier = verifiers.get(clear_m)
                if verifier is None and points is not None:
                    verifier = verifiers[clear_m] = GraspVerifier(
                        in_camera,
                        observe_object(points, support),
                        config,
                        clear_object_m=clear_m,
                        search=search,
                    )
                moving = verifier.search if searching and verifier is not None else None
                try:
                    row = choose_grasp(
                        part, force=False, support_depth_m=estimated, holds=verifier, search=moving
                    )
                except InputError:
                    held[policy].append(REFUSED)
                    continue
                if verifier is None or row not in verifier.poses:  # as retargeted: hug sim's record
                    held[policy].append(outcome(success, true, inside, row))
                    continue
                o = true_objects.run(name, verifier.executed(row), part, row)
                held[policy].append(
                    outcome(
                        *(np.array([x]) for x in (o.success, o.table_penetration_m)),
                        np.array([o.object_penetration_m <= max_inside_m]),
                        0,
                    )
                )
        held["best-ranked"].append(outcome(success, true, inside, 0))
        clear = true <= MAX_DEPTH_M
        any_clear, any_strict = (success & clear).any(), (success & clear & inside).any()
        held["any"].append((bool(success.any()), bool(any_clear), False, False, bool(any_strict)))
    table = {}
    for policy, values in held.items():
        if not values:
            continue
        x = np.array(values, float)
        sr, strict = 100 * x[:, 0].mean(), 100 * x[:, 1].mean()
        se, strict_se, both_se = (100 * x[:, i].std(ddof=1) / np.sqrt(len(x)) for i in (0, 1, 4))
        both = 100 * x[:, 4].mean()
        table[policy] = {
            "sr": sr, "se": se, "strict_sr": strict, "strict_se": strict_se, "views": len(x),
            "refused": int(x[:, 2].sum()), "into_table": int(x[:, 3].sum()),
            "clear_of_both_sr": both, "clear_of_both_se": both_se,
        }  # fmt: skip
        click.echo(
            f"{robot.robot:8s} {policy:34s} SR {sr:5.1f} ± {se:.1f} %, clear of the table {strict:5.1f} ± "
            f"{strict_se:.1f} %, of the table and the object {both:5.1f} ± {both_se:.1f} % over "
            f"{len(x)} views; refused {int(x[:, 2].sum())}, into the table {int(x[:, 3].sum())}"
        )
    # What each check changes, view by view (paired): a policy against the one before it.
    clear_policy = "reachable, clear of the support"
    for key, (new, old) in {
        "paired_clear_minus_reachable": (clear_policy, "reachable"),
        "paired_verified_minus_clear": (VERIFIED, clear_policy),
        "paired_cleared_minus_verified": (CLEARED, VERIFIED),
        "paired_searched_minus_cleared": (SEARCHED, CLEARED),
    }.items():
        if not held[new]:
            continue
        columns = [0, 1, 4]  # SR, clear of the table, clear of the table and the object
        diff = np.array(held[new], float)[:, columns] - np.array(held[old], float)[:, columns]
        mean, se = 100 * diff.mean(axis=0), 100 * diff.std(axis=0, ddof=1) / np.sqrt(len(diff))
        table[key] = {
            "sr": mean[0], "se": se[0], "strict_sr": mean[1], "strict_se": se[1],
            "clear_of_both_sr": mean[2], "clear_of_both_se": se[2],
        }  # fmt: skip
        click.echo(
            f"{robot.robot:8s} {new!r} − {old!r}, paired: SR {mean[0]:+.1f} ± {se[0]:.1f}, "
            f"clear of the table {mean[1]:+.1f} ± {se[1]:.1f}, of both {mean[2]:+.1f} ± {se[2]:.1f} points"
        )
    if json_out is not None:
        json_out.write_text(json.dumps({"robot": robot.robot, "policies": table}, indent=2) + "\n")


if __name__ == "__main__":
    main()
