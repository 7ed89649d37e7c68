"""``hug retarget``, ``hug sim`` and ``hug execute``: from MANO grasps to robot hands."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path
from typing import TYPE_CHECKING, cast

import click
import numpy as np

from hug_grasp.cli.options import (
    checkpoint_options,
    load_method,
    parse_click,
    robot_hand_option,
    samples_option,
    search_option,
)
from hug_grasp.cli_errors import OutputPath, reports_input_errors
from hug_grasp.errors import InputError

if TYPE_CHECKING:
    from hug_grasp.prediction.numpy_predictor import NumpyPredictor
    from hug_grasp.prediction.predictor import Predictor


@click.command("retarget")
@click.option(
    "--grasps",
    "grasps_file",
    type=click.Path(path_type=Path),
    required=True,
    help="A hug.grasps file (hug predict, hug bench, aria2mano, aria2mesh).",
)
@robot_hand_option(required=True)
@click.option(
    "--mano",
    "mano_file",
    type=click.Path(path_type=Path),
    required=True,
    help="The canonical hand (hand.npz) the grasps were made with.",
)
@click.option(
    "--max-error",
    type=click.FloatRange(0, min_open=True),
    default=0.02,
    show_default=True,
    help="Fingertip distance (m) above which a grasp is flagged unreachable.",
)
@click.option(
    "--palm",
    type=click.Choice(["fixed", "free"]),
    default=None,
    help="fixed: the robot hand at the fixed per-hand offset from the MANO palm, fingertips matched; "
    "free: the hand may move by up to 3 cm / 25 deg so its fingers reach the human's contacts "
    "[default: free; fixed with --sequence].",
)
@click.option("--sequence", is_flag=True, help="Rows are a time series: warm-start each from the last.")
@click.option(
    "--alpha",
    type=click.FloatRange(0, 1, min_open=True),
    default=1.0,
    show_default=True,
    help="Low-pass factor for --sequence (1: no smoothing).",
)
@click.option("-o", "--output", type=OutputPath(folder=False), required=True, help="Output .npz file.")
@reports_input_errors
def retarget_cmd(
    *,
    grasps_file: Path,
    robot: str,
    mano_file: Path,
    max_error: float,
    palm: str | None,
    sequence: bool,
    alpha: float,
    output: Path,
) -> None:
    """Retarget MANO grasps to a robot hand: joint targets, wrist pose and pre-grasp per grasp.

    Writes a hug.robot_grasps npz (docs/formats.md §11a). Grasps whose fingertips cannot be
    reached within --max-error are kept but flagged (reachable = false) and reported.
    """
    from hug_grasp.io.canonical_hand import load_canonical_hand
    from hug_grasp.io.grasps import read_grasps
    from hug_grasp.io.robot_grasps import write_robot_grasps
    from hug_grasp.retarget.grasps import retarget_grasps
    from hug_grasp.retarget.solver import RobotHand
    from hug_grasp.robots.config import load_robot_hand

    hand = RobotHand(load_robot_hand(robot))
    result = retarget_grasps(
        read_grasps(grasps_file),
        load_canonical_hand(mano_file),
        hand,
        max_error_m=max_error,
        sequence=sequence,
        alpha=alpha,
        palm=palm,
    )
    write_robot_grasps(output, result, source=str(grasps_file), max_error_m=max_error)
    worst = result.tip_error_m.max(1)
    bad = int((~result.reachable).sum())
    click.echo(
        f"{len(worst)} grasps -> {hand.config.name}: fingertip error median "
        f"{np.median(worst) * 1000:.1f} mm, max {worst.max() * 1000:.1f} mm -> {output}"
    )
    if bad:
        click.echo(
            f"warning: {bad} grasps unreachable (fingertip error > {max_error * 1000:.0f} mm; "
            f"worst {worst.max() * 1000:.1f} mm): flagged reachable = false",
            err=True,
        )


@click.command("sim")
@click.option("--bench", "bench", type=click.Path(path_type=Path), required=True, help="A HUG-Bench folder.")
@robot_hand_option(help="ability, wuji, or a hug.robot_hand config with an MJCF.", required=True)
@click.option(
    "--grasps",
    "grasps_file",
    type=click.Path(path_type=Path),
    default=None,
    help="MANO grasps in the bench world frame [default: BENCH/oracle.grasps.npz]; retargeted first.",
)
@click.option(
    "--robot-grasps",
    "robot_file",
    type=click.Path(path_type=Path),
    default=None,
    help="Already retargeted grasps (hug retarget output) instead of --grasps.",
)
@click.option(
    "--palm",
    type=click.Choice(["fixed", "free"]),
    default="free",
    show_default=True,
    help="With --grasps: how they are retargeted (see hug retarget --help).",
)
@click.option(
    "--split",
    type=click.Choice(["val", "test", "all"]),
    default="all",
    show_default=True,
    help="Simulate only the grasps of the benchmark's objects in this split.",
)
@click.option(
    "--clear/--as-retargeted",
    default=False,
    show_default=True,
    help="--clear: before each grasp runs, open its fingers (and if need be back the hand off "
    "along its approach) until the pose is at most the protocol's max_penetration_m (10 mm) "
    "into the object and 5 mm into the table, then close toward the retargeted grasp: plans an "
    "arm could run (records.json: cleared_opened, cleared_back_m, cleared_left_m).",
)
@search_option(
    "The robot hand's own oracle on the mesh, as the MANO oracle grasps are verified: try up to "
    "N (at most {moves}) rigid moves of each grasp about its fingertips (deeper, shallower, "
    "turned, tilted; each cleared first with --clear) and keep the first that holds "
    "(records.json: search_move, -1 when none held, and search_tried). 0: the grasps as given."
)
@click.option("-o", "--output", type=OutputPath(folder=True), required=True, help="Results folder.")
@reports_input_errors
def sim_cmd(
    *,
    bench: Path,
    robot: str,
    grasps_file: Path | None,
    robot_file: Path | None,
    palm: str,
    split: str,
    clear: bool,
    search: int,
    output: Path,
) -> None:
    """Execute retargeted grasps on the benchmark's objects with a simulated robot hand.

    Writes OUT/records.json (the per-grasp outcomes, hug.grasp_records), scored by 'aria2mesh
    bench score' into OUT/results.json (hug.bench_results, with "robot"), report.md and the
    plot: the same tables as MANO grasps get from 'aria2mesh bench eval'. Needs aria2mesh
    (pip install 'hug-grasp[bench]').
    """
    from hug_grasp.evaluation.aria2mesh import aria2mesh_command
    from hug_grasp.io.canonical_hand import load_canonical_hand
    from hug_grasp.io.grasps import read_grasps
    from hug_grasp.io.robot_grasps import read_robot_grasps, write_robot_grasps
    from hug_grasp.retarget.grasps import retarget_grasps
    from hug_grasp.retarget.solver import RobotHand
    from hug_grasp.robots.config import load_robot_hand
    from hug_grasp.sim.bench_sim import simulate_bench

    aria2mesh_command()  # scoring needs aria2mesh: say so before simulating anything
    hand = RobotHand(load_robot_hand(robot))
    if robot_file is not None:
        source, retargeted = robot_file, read_robot_grasps(robot_file)
        if retargeted.robot != hand.config.name or retargeted.joint_names != hand.config.joints:
            raise InputError(
                f"{robot_file}: grasps retargeted for the {retargeted.robot} hand "
                f"({len(retargeted.joint_names)} joints), not for {hand.config.name} "
                f"({len(hand.config.joints)}); retarget them with --robot-hand {hand.config.name}"
            )
    else:
        source = grasps_file or bench / "oracle.grasps.npz"
        mano = load_canonical_hand(bench / "hand.npz")
        retargeted = retarget_grasps(read_grasps(source), mano, hand, palm=palm)
        write_robot_grasps(output / f"{hand.config.name}.robot_grasps.npz", retargeted, source=str(source))
    table = simulate_bench(
        bench,
        retargeted,
        hand.config,
        output,
        split=split,
        grasps_file=str(source),
        clear=clear,
        search=search,
    )
    sr = table.get("success_rate_pct", {})
    wins, objects = table.get("objects_with_success", 0), table.get("objects", 0)
    click.echo(
        f"{hand.config.name}: SR {sr.get('mean') or 0:.1f} ± {sr.get('se') or 0:.1f} % over "
        f"{table.get('grasps', 0)} grasps, {wins}/{objects} objects with a success -> {output}"
    )


def _load_transform(path: Path | None) -> np.ndarray | None:
    if path is None:
        return None
    try:
        T = np.load(path) if path.suffix == ".npy" else np.asarray(json.loads(path.read_text()), np.float64)
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise InputError(f"--camera-pose {path}: expected a 4x4 matrix (.npy or JSON) ({exc})") from None
    if T.shape != (4, 4) or not np.allclose(T[3], [0, 0, 0, 1]):
        raise InputError(f"--camera-pose {path}: expected a 4x4 rigid transform")
    return T


@click.command("execute")
@click.option(
    "--robot",
    type=click.Choice(["sim", "xarm-ability", "nero-wuji"]),
    default="sim",
    show_default=True,
    help="sim: the hand floating in MuJoCo; xarm-ability / nero-wuji: real arms and hands.",
)
@robot_hand_option(
    "sim_hand", help="ability, wuji or a config, for --robot sim.", default="ability", show_default=True
)
@click.option("--rgbd", "rgbd", type=click.Path(path_type=Path), required=True, help="RGB-D frame npz.")
@click.option(
    "--click",
    "click_uv",
    callback=parse_click,
    required=True,
    metavar="U,V",
    help="Pixel on the object to grasp (column,row).",
)
@checkpoint_options
@samples_option(
    32,
    "Grasps to sample and rank; with --verify, more samples give more candidates that may lift the "
    "observed object.",
)
@click.option(
    "--camera-pose",
    "T_base_camera",
    type=click.Path(path_type=Path),
    default=None,
    help="The camera's pose in the arm's base frame (T_base_camera: 4x4 rigid, .npy or JSON); needed "
    "with --send.",
)
@click.option("--send", is_flag=True, help="Really command the hardware (default: dry-run, nothing is sent).")
@click.option("--port", default=None, help="Ability hand serial port, e.g. /dev/ttyUSB0.")
@click.option("--ip", default=None, help="xArm controller address.")
@click.option("--channel", default="can0", show_default=True, help="NERO CAN channel.")
@click.option(
    "--force",
    is_flag=True,
    help="Execute a grasp even when none is reachable and clear of the table: the best-ranked "
    "reachable one, else the best-ranked (default: refuse).",
)
@click.option(
    "--verify/--no-verify",
    default=True,
    show_default=True,
    help="First simulate the candidates, best-ranked first, on the object as the frame sees it "
    "(its completed convex hull) and execute the first that lifts it (none: the best-ranked one).",
)
@click.option(
    "--clear/--as-retargeted",
    default=True,
    show_default=True,
    help="With --verify: before each candidate is simulated, open its fingers (and if need be "
    "back the hand off along its approach) until its pose is at most 4 mm into the observed "
    "object and 5 mm into the support; the hand then closes toward the retargeted grasp.",
)
@search_option(
    "With --verify, when no candidate lifts the observed object as retargeted: try the first N "
    "(at most {moves}) rigid moves of each candidate about its fingertips, best-ranked first, "
    "and execute the first that lifts it (execution.json: search_move). 0: no moves.",
    default=16,
)
@click.option("-o", "--output", type=OutputPath(folder=True), required=True, help="Output folder.")
@reports_input_errors
def execute_cmd(
    *,
    robot: str,
    sim_hand: str,
    rgbd: Path,
    click_uv: tuple[int, int],
    checkpoint: Path | None,
    dinov2: Path | None,
    device: str,
    precision: str,
    engine: str,
    guidance: float | None,
    samples: int,
    T_base_camera: Path | None,
    send: bool,
    port: str | None,
    ip: str | None,
    channel: str,
    force: bool,
    verify: bool,
    clear: bool,
    search: int,
    output: Path,
) -> None:
    """Predict a grasp in a frame, retarget it, plan it and execute it.

    The K predictions are retargeted to the robot's hand. The candidates are those it reaches
    (every fingertip within 20 mm) without putting the hand more than 5 mm into the support
    surface (the table, estimated from the frame's depth); none: refused unless --force. With
    --verify (the default) they are simulated, best-ranked first, on the observed object, and
    the first that lifts it is planned, else the first that one of its moves makes lift it
    (--search), else the best-ranked one (pre-grasp, approach,
    force-close, lift) and sent through the safety layer (joint, velocity and
    workspace limits, heartbeat watchdog, stop on any error or a reply that does not parse).
    Real robots stay in dry-run unless --send. Writes OUT/ (prediction, robot_grasps.npz, plan.npz,
    execution.json).
    """
    from hug_grasp.execution.grasp_sim import SimProtocol
    from hug_grasp.execution.session import RobotSetup, execute_prediction
    from hug_grasp.io.rgbd_frame import read_rgbd_frame
    from hug_grasp.prediction.frame import predict_frame
    from hug_grasp.prediction.loading import checkpoint_summary
    from hug_grasp.prediction.outputs import save_prediction

    setup = RobotSetup(
        robot,
        sim_hand,
        send,
        port,
        ip,
        channel,
        _load_transform(T_base_camera),
        force=force,
        verify=verify,
        clear=clear,
        search=search,
    )
    setup.check()
    frame = read_rgbd_frame(rgbd)
    predictor = load_method(
        "model",
        checkpoint,
        dinov2=dinov2,
        device=device,
        precision=precision,
        engine=engine,
        guidance=guidance,
    ).predictor
    prediction = predict_frame(predictor, frame, click_uv, samples=samples, rank=True)
    model = cast("Predictor | NumpyPredictor", predictor)  # method "model": the checkpoint's, with its hand
    record = execute_prediction(prediction, frame, model.hand, setup, output)
    save_prediction(
        output / "prediction", prediction, frame, {**checkpoint_summary(checkpoint), "samples": samples}
    )
    inside_m, limit_m = record["verify_object_penetration_m"], SimProtocol().max_penetration_m
    if inside_m is not None and inside_m > limit_m:
        click.echo(
            f"warning: the planned grasp pose reaches {inside_m * 1000:.0f} mm into the observed object "
            f"(the strict limit is {limit_m * 1000:.0f} mm): the hand will push "
            "it as it closes",
            err=True,
        )
    mode = "dry-run" if setup.dry_run else robot
    stopped = "" if record["completed"] else ", stopped: " + str(record["stopped_reason"])
    click.echo(
        f"{record['hand']} via {mode}: {record['commands']} commands over {record['duration_s']:.1f} s"
        f"{stopped} -> {output}"
    )
