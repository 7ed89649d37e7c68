"""The ``hug`` command line: a thin layer over the library functions."""

from __future__ import annotations

import json
from pathlib import Path

import click
import numpy as np

from hug_grasp import __version__
from hug_grasp.cli_errors import CliError, reports_input_errors
from hug_grasp.errors import InputError


class _LazyGroup(click.Group):
    """Imports ``hug.train`` (torch, webdataset, the model) only when ``train`` is invoked."""

    def get_command(self, ctx: click.Context, name: str) -> click.Command | None:
        if name == "train":
            from hug_grasp.train import main as train_main

            return train_main
        return super().get_command(ctx, name)

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted([*super().list_commands(ctx), "train"])


@click.group(
    cls=_LazyGroup,
    context_settings={"help_option_names": ["-h", "--help"]},
    epilog="Run 'hug COMMAND --help' for the options of each command.",
)
@click.version_option(__version__, prog_name="hug")
def main() -> None:
    """Human Universal Grasping: predict natural human grasps and execute them on robot hands.

    \b
    hand-info   check and describe a canonical-hand file (hand.npz from aria2mano)
    model-info  per-module parameter counts of a model configuration, next to the paper's
    train       train the grasp model on an aria2mano dataset (torchrun -m hug_grasp.train for DDP)
    predict     K grasps for the object under a click in an RGB-D frame, with an overlay picture
    bench       predict on every HUG-Bench view and score the grasps with 'aria2mesh bench eval'
    retarget    MANO grasps -> Ability / WUJI (or any URDF) joint targets, wrist and pre-grasp poses
    robot-info  describe a robot hand (shipped name or config): joints, limits, couplings, tips
    sim         a robot hand executes retargeted bench grasps in MuJoCo; results as bench eval's
    execute     predict -> retarget -> plan -> run on a robot (MuJoCo, xArm + Ability, NERO + WUJI)
    """


def parse_click(ctx: click.Context, param: click.Parameter, value: str | None) -> tuple[int, int] | None:
    if value is None:
        return None
    try:
        u, v = (int(x) for x in value.split(","))
    except ValueError:
        raise CliError(f"--click: expected U,V integer pixels, got {value!r}") from None
    return u, v


def method_option(f):
    """``--method``: the trained model, or the geometric baseline on the same inputs."""
    return click.option(
        "--method",
        type=click.Choice(["model", "heuristic"]),
        default="model",
        show_default=True,
        help="model: the trained flow model (--checkpoint); heuristic: the geometric baseline "
        "(palm along the view ray, power or precision grasp by size, fingers closed to contact).",
    )(f)


def load_method(method: str, checkpoint, dinov2, device: str, precision: str, mano_file: Path | None):
    """The predictor of ``method``: a checkpoint's model, or the heuristic for ``mano_file``'s hand."""
    if method == "heuristic":
        from hug_grasp.inference.heuristic import HeuristicPredictor
        from hug_grasp.io.canonical_hand import load_canonical_hand

        if mano_file is None:
            raise InputError("--mano: --method heuristic needs the canonical hand (hand.npz) to grasp with")
        return HeuristicPredictor(load_canonical_hand(mano_file))
    from hug_grasp.inference.predictor import Predictor

    return Predictor.from_checkpoint(checkpoint, None if dinov2 is None else str(dinov2), device, precision)


def checkpoint_options(f):
    """--checkpoint, --dinov2, --device and --precision, shared by predict and bench."""
    f = click.option("--precision", type=click.Choice(["auto", "fp32", "bf16"]), default="auto",
                     show_default=True, help="The flow transformer's weights; auto: bf16 where the device "
                     "computes it natively (CUDA, AVX512-BF16/AMX CPUs), else fp32.")(f)  # fmt: skip
    f = click.option("--device", default="cpu", show_default=True, help="torch device, e.g. cuda:0.")(f)
    f = click.option(
        "--dinov2",
        type=click.Path(path_type=Path),
        default=None,
        help="DINOv2-B/14-reg4 weights for default-config checkpoints ($HUG_DINOV2).",
    )(f)
    return click.option(
        "--checkpoint",
        type=click.Path(path_type=Path),
        default=None,
        help="A checkpoint folder from hug train, e.g. RUN/last ($HUG_CHECKPOINT).",
    )(f)


@main.command("hand-info")
@click.argument("hand_file", type=click.Path(path_type=Path))
@reports_input_errors
def hand_info(hand_file: Path) -> None:
    """Check a canonical-hand file (format, version, shapes, checksum) and describe it."""
    from hug_grasp.io.canonical_hand import describe, load_canonical_hand

    click.echo(describe(load_canonical_hand(hand_file)))


# Per-module counts the paper reports (its model section); None where it gives none.
PAPER_COUNTS = {
    "image encoder": 86_583_552,
    "PointNeXt": 15_587_776,
    "flow transformer": 37_682_374,
}
COUNT_NOTES = {
    "image encoder": "the reg4 layout at 224 (model/vit.py) has no mask token and 256 (not 1 + 37x37) "
    "position rows; the weights are the same",
    "PointNeXt": "PointNeXt-B depth at width 64 (openpoints' layout: 15,259,072 with the whole "
    "decoder), decoded only to the 256-token level; the paper's count is 328,704 above the whole "
    "U-Net (one 640->512 projection?)",
}


@main.command("model-info")
@click.option(
    "--config", "config", type=click.Choice(["default", "small"]), default="default", show_default=True
)
@reports_input_errors
def model_info(config: str) -> None:
    """Parameter counts per module (DINOv2 built without weights), and the paper's where known."""
    from hug_grasp.model.hug_model import HugConfig, HugModel, parameter_counts

    cfg = HugConfig() if config == "default" else HugConfig.small()
    counts = parameter_counts(HugModel(cfg, load_dinov2=False))
    click.echo(f"{'module':34s} {'ours':>12s} {'paper':>12s}  difference")
    for name, n in counts.items():
        paper = PAPER_COUNTS.get(name) if config == "default" else None
        diff = f"{100 * (n - paper) / paper:+.2f} %" if paper else ""
        click.echo(f"{name:34s} {n:>12,} {f'{paper:,}' if paper else '':>12}  {diff}")
        if paper and name in COUNT_NOTES and abs(n - paper) / paper > 0.02:
            click.echo(f"{'':34s} note: {COUNT_NOTES[name]}")
        elif paper and name in COUNT_NOTES:
            click.echo(f"{'':34s} ({COUNT_NOTES[name]})")
    click.echo(f"{'total':34s} {sum(counts.values()):>12,}")


@main.command("predict")
@click.option(
    "--rgbd",
    "rgbd",
    type=click.Path(path_type=Path),
    required=True,
    help="RGB-D frame npz: rgb (H,W,3) uint8, depth (H,W) float metres, K (3,3).",
)
@click.option(
    "--click",
    "click_uv",
    callback=parse_click,
    default=None,
    metavar="U,V",
    help="Pixel on the object to grasp (column,row).",
)
@click.option("--object", "object_name", default=None, help="Use the frame header's click for this object.")
@method_option
@click.option("--mano", "mano_file", type=click.Path(path_type=Path), default=None,
              help="With --method heuristic: the canonical hand (hand.npz) to grasp with.")  # fmt: skip
@checkpoint_options
@click.option(
    "--samples",
    "-k",
    type=click.IntRange(1, 1024),
    default=16,
    show_default=True,
    help="Grasps to sample (one batch).",
)
@click.option(
    "--steps", type=click.IntRange(1), default=50, show_default=True, help="Euler steps of the flow."
)
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--rank", is_flag=True, help="Order grasps by a contact/penetration score against the depth.")
@click.option(
    "-o",
    "--output",
    type=click.Path(path_type=Path),
    default=None,
    help="Output folder [default: hug_predict/<frame name>].",
)
@reports_input_errors
def predict(
    rgbd: Path,
    click_uv: tuple[int, int] | None,
    object_name: str | None,
    method: str,
    mano_file: Path | None,
    checkpoint: Path | None,
    dinov2: Path | None,
    device: str,
    precision: str,
    samples: int,
    steps: int,
    seed: int,
    rank: bool,
    output: Path | None,
) -> None:
    """Predict K grasps for the object under --click in an RGB-D frame.

    Writes OUT/grasps.grasps.npz (hug.grasps, camera frame), OUT/prediction.json (scores,
    distances, timings) and OUT/overlay.png (the hands drawn on the image).
    """
    from hug_grasp.inference.frame import read_rgbd_frame
    from hug_grasp.inference.outputs import save_prediction
    from hug_grasp.inference.predictor import predict_frame

    frame = read_rgbd_frame(rgbd)
    if click_uv is None:
        if object_name is None:
            raise InputError("--click: expected U,V (or --object NAME with a click in the frame's header)")
        if object_name not in frame.clicks:
            raise InputError(
                f"--object {object_name}: not among the clicks of {rgbd} "
                f"({', '.join(frame.clicks) or 'none'})"
            )
        click_uv = frame.clicks[object_name]
    predictor = load_method(method, checkpoint, dinov2, device, precision, mano_file)
    result = predict_frame(predictor, frame, click_uv, samples, steps, seed, rank)
    out = output or Path("hug_predict") / rgbd.stem
    meta = {"method": method, "checkpoint": str(checkpoint), "samples": samples, "steps": steps, "seed": seed}
    summary = save_prediction(out, result, frame, meta)
    best = summary["grasps"][0]
    click.echo(
        f"{samples} grasps in {summary['timing_s']['total']:.2f} s, first wrist "
        f"{best['wrist_to_query_m'] * 100:.1f} cm from the query point -> {out}"
    )


@main.command("bench")
@click.option(
    "--bench",
    "bench",
    type=click.Path(path_type=Path),
    required=True,
    help="A HUG-Bench folder from 'aria2mesh bench build'.",
)
@method_option
@checkpoint_options
@click.option("--split", type=click.Choice(["val", "test", "all"]), default="val", show_default=True)
@click.option(
    "--samples",
    "-k",
    type=click.IntRange(1, 1024),
    default=4,
    show_default=True,
    help="Grasps per object and view.",
)
@click.option("--steps", type=click.IntRange(1), default=50, show_default=True)
@click.option("--seed", type=int, default=0, show_default=True)
@click.option(
    "--workers", type=click.IntRange(1), default=1, show_default=True, help="aria2mesh eval workers."
)
@click.option("-o", "--output", type=click.Path(path_type=Path), required=True, help="Results folder.")
@reports_input_errors
def bench(
    bench: Path,
    method: str,
    checkpoint: Path | None,
    dinov2: Path | None,
    device: str,
    precision: str,
    split: str,
    samples: int,
    steps: int,
    seed: int,
    workers: int,
    output: Path,
) -> None:
    """Predict grasps on every view of a benchmark and evaluate them with 'aria2mesh bench eval'.

    Writes OUT/predicted.grasps.npz (world frame) and aria2mesh's OUT/results.json, report.md
    and plot.
    """
    from hug_grasp.inference.bench import run_bench

    predictor = load_method(method, checkpoint, dinov2, device, precision, bench / "hand.npz")
    table = run_bench(predictor, bench, output, split, samples, steps, seed, workers)
    sr = table.get("success_rate_pct", {})
    click.echo(
        f"SR {sr.get('mean') or 0:.1f} ± {sr.get('se') or 0:.1f} % over {table.get('grasps', 0)} grasps, "
        f"{table.get('objects_with_success', 0)}/{table.get('objects', 0)} objects with a success -> {output}"
    )


@main.command("retarget")
@click.option("--grasps", "grasps_file", type=click.Path(path_type=Path), required=True,
              help="A hug.grasps file (hug predict, hug bench, aria2mano, aria2mesh).")  # fmt: skip
@click.option("--hand", "robot", required=True, help="ability, wuji, or a hug.robot_hand JSON config.")
@click.option("--mano", "mano_file", type=click.Path(path_type=Path), required=True,
              help="The canonical hand (hand.npz) the grasps were made with.")  # fmt: skip
@click.option("--max-error", type=click.FloatRange(0, min_open=True), default=0.02, show_default=True,
              help="Fingertip distance (m) above which a grasp is flagged unreachable.")  # fmt: skip
@click.option("--sequence", is_flag=True, help="Rows are a time series: warm-start each from the last.")
@click.option("--alpha", type=click.FloatRange(0, 1, min_open=True), default=1.0, show_default=True,
              help="Low-pass factor for --sequence (1: no smoothing).")  # fmt: skip
@click.option("-o", "--output", type=click.Path(path_type=Path), required=True, help="Output .npz file.")
@reports_input_errors
def retarget_cmd(grasps_file: Path, robot: str, mano_file: Path, max_error: float, sequence: bool,
                 alpha: float, output: Path) -> None:  # fmt: skip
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
    result = retarget_grasps(read_grasps(grasps_file), load_canonical_hand(mano_file), hand, max_error,
                             sequence, alpha)  # fmt: skip
    write_robot_grasps(output, result, source=str(grasps_file), max_error_m=max_error)
    worst = result.tip_error_m.max(1)
    bad = int((~result.reachable).sum())
    click.echo(f"{len(worst)} grasps -> {hand.config.name}: fingertip error median "
               f"{np.median(worst) * 1000:.1f} mm, max {worst.max() * 1000:.1f} mm -> {output}")  # fmt: skip
    if bad:
        click.echo(f"warning: {bad} grasps unreachable (fingertip error > {max_error * 1000:.0f} mm; "
                   f"worst {worst.max() * 1000:.1f} mm): flagged reachable = false", err=True)  # fmt: skip


@main.command("robot-info")
@click.argument("robot")
@reports_input_errors
def robot_info(robot: str) -> None:
    """Describe a robot hand: a shipped name (ability, wuji) or a hug.robot_hand config."""
    from hug_grasp.retarget.solver import RobotHand
    from hug_grasp.robots.config import load_robot_hand

    hand = RobotHand(load_robot_hand(robot))
    c = hand.config
    click.echo(f"{c.name} ({c.side}): {c.urdf}")
    for name, lo, hi, op in zip(c.joints, c.lower, c.upper, c.open, strict=True):
        click.echo(f"  {name:24s} [{lo:+.3f}, {hi:+.3f}] rad, open {op:+.3f}")
    for k in c.coupled:
        click.echo(f"  {k.name:24s} = {k.multiplier:.8g} * {k.source} + {k.offset:.8g}")
    tips = hand.points(np.array([c.open]), list(c.tip_links.values()))[0].numpy() * 1000
    for (finger, link), p in zip(c.tip_links.items(), tips, strict=True):
        click.echo(f"  tip {finger:7s} {link:18s} at ({p[0]:+.1f}, {p[1]:+.1f}, {p[2]:+.1f}) mm (open pose)")


@main.command("sim")
@click.option("--bench", "bench", type=click.Path(path_type=Path), required=True, help="A HUG-Bench folder.")
@click.option(
    "--hand", "robot", required=True, help="ability, wuji, or a hug.robot_hand config with an MJCF."
)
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
@click.option("--split", type=click.Choice(["val", "test", "all"]), default="all", show_default=True)
@click.option("-o", "--output", type=click.Path(path_type=Path), required=True, help="Results folder.")
@reports_input_errors
def sim_cmd(bench: Path, robot: str, grasps_file: Path | None, robot_file: Path | None, split: str,
            output: Path) -> None:  # fmt: skip
    """Execute retargeted grasps on the benchmark's objects with a simulated robot hand.

    Writes OUT/results.json (hug.bench_results, with "robot") and OUT/report.md, like
    'aria2mesh bench eval' for MANO grasps, so robot and human grasps compare on one table.
    """
    from hug_grasp.io.canonical_hand import load_canonical_hand
    from hug_grasp.io.grasps import read_grasps
    from hug_grasp.io.robot_grasps import read_robot_grasps, write_robot_grasps
    from hug_grasp.retarget.grasps import retarget_grasps
    from hug_grasp.retarget.solver import RobotHand
    from hug_grasp.robots.config import load_robot_hand
    from hug_grasp.sim.bench_sim import simulate_bench

    hand = RobotHand(load_robot_hand(robot))
    if robot_file is not None:
        source, retargeted = robot_file, read_robot_grasps(robot_file)
    else:
        source = grasps_file or bench / "oracle.grasps.npz"
        mano = load_canonical_hand(bench / "hand.npz")
        retargeted = retarget_grasps(read_grasps(source), mano, hand)
        write_robot_grasps(output / f"{hand.config.name}.robot_grasps.npz", retargeted, source=str(source))
    table = simulate_bench(bench, retargeted, hand.config, output, split, str(source))
    sr = table.get("success_rate_pct", {})
    wins, objects = table.get("objects_with_success", 0), table.get("objects", 0)
    click.echo(
        f"{hand.config.name}: SR {sr.get('mean') or 0:.1f} ± {sr.get('se') or 0:.1f} % over "
        f"{table.get('grasps', 0)} grasps, {wins}/{objects} objects with a success -> {output}"
    )


ROBOTS = {"sim": None, "xarm-ability": "ability", "nero-wuji": "wuji"}


def _load_transform(path: Path | None) -> np.ndarray | None:
    if path is None:
        return None
    try:
        T = np.load(path) if path.suffix == ".npy" else np.asarray(json.loads(path.read_text()), np.float64)
    except (OSError, ValueError) as exc:
        raise InputError(f"--T-base-camera {path}: expected a 4x4 matrix (.npy or JSON) ({exc})") from None
    if T.shape != (4, 4) or not np.allclose(T[3], [0, 0, 0, 1]):
        raise InputError(f"--T-base-camera {path}: expected a 4x4 rigid transform")
    return T


@main.command("execute")
@click.option(
    "--robot",
    type=click.Choice(list(ROBOTS)),
    default="sim",
    show_default=True,
    help="sim: the hand floating in MuJoCo; xarm-ability / nero-wuji: real arms and hands.",
)
@click.option("--hand", "sim_hand", default="ability", show_default=True, help="The hand for --robot sim.")
@click.option("--rgbd", "rgbd", type=click.Path(path_type=Path), required=True, help="RGB-D frame npz.")
@click.option("--click", "click_uv", callback=parse_click, required=True, metavar="U,V")
@checkpoint_options
@click.option("--samples", "-k", type=click.IntRange(1, 1024), default=16, show_default=True)
@click.option(
    "--T-base-camera",
    "T_file",
    type=click.Path(path_type=Path),
    default=None,
    help="The camera in the arm's base frame (4x4, .npy or JSON); needed with --send.",
)
@click.option("--send", is_flag=True, help="Really command the hardware (default: dry-run, nothing is sent).")
@click.option("--port", default=None, help="Ability hand serial port, e.g. /dev/ttyUSB0.")
@click.option("--ip", default=None, help="xArm controller address.")
@click.option("--channel", default="can0", show_default=True, help="NERO CAN channel.")
@click.option("-o", "--output", type=click.Path(path_type=Path), required=True, help="Output folder.")
@reports_input_errors
def execute_cmd(
    robot: str,
    sim_hand: str,
    rgbd: Path,
    click_uv: tuple[int, int],
    checkpoint: Path | None,
    dinov2: Path | None,
    device: str,
    precision: str,
    samples: int,
    T_file: Path | None,
    send: bool,
    port: str | None,
    ip: str | None,
    channel: str,
    output: Path,
) -> None:
    """Predict a grasp in a frame, retarget it, plan it and execute it.

    The best-ranked of K predictions is retargeted to the robot's hand, planned (pre-grasp,
    approach, force-close, lift) and sent through the safety layer (joint, velocity and
    workspace limits, heartbeat watchdog, stop on any error). Real robots stay in dry-run
    unless --send. Writes OUT/ (prediction, robot_grasps.npz, plan.npz, execution.json).
    """
    from hug_grasp.drivers.safety import Limits, Safety
    from hug_grasp.execution.plan import PlanLimits, plan_grasp
    from hug_grasp.execution.run import execute
    from hug_grasp.inference.frame import read_rgbd_frame
    from hug_grasp.inference.outputs import save_prediction
    from hug_grasp.inference.predictor import predict_frame
    from hug_grasp.io.atomic import write_json
    from hug_grasp.io.npz import write_npz
    from hug_grasp.io.robot_grasps import write_robot_grasps
    from hug_grasp.retarget.grasps import retarget_grasps
    from hug_grasp.retarget.solver import RobotHand
    from hug_grasp.robots.config import load_robot_hand

    T_base_camera = _load_transform(T_file)
    if send and robot != "sim" and T_base_camera is None:
        raise InputError(
            "--T-base-camera: required with --send (where the camera sits in the arm's base frame)"
        )
    frame = read_rgbd_frame(rgbd)
    predictor = load_method("model", checkpoint, dinov2, device, precision, None)
    prediction = predict_frame(predictor, frame, click_uv, samples, rank=True)
    hand = RobotHand(load_robot_hand(ROBOTS[robot] or sim_hand))
    config = hand.config
    retargeted = retarget_grasps(prediction.grasps, predictor.hand, hand)
    limits = PlanLimits()
    plan = plan_grasp(retargeted, 0, config, limits)
    if robot == "sim":
        from hug_grasp.drivers.mujoco_sim import MujocoRobot

        arm = hand_device = MujocoRobot(config, limits.dt)
        T_base_frame = frame.T_world_camera if frame.T_world_camera is not None else np.eye(4)
    elif robot == "xarm-ability":
        from hug_grasp.drivers.ability import AbilitySerialHand
        from hug_grasp.drivers.xarm import XArm

        arm, hand_device = (
            XArm(ip, dry_run=not send),
            AbilitySerialHand(config.joints, port=port, dry_run=not send),
        )
        T_base_frame = T_base_camera if T_base_camera is not None else np.eye(4)
    else:
        from hug_grasp.drivers.nero import NeroArm
        from hug_grasp.drivers.wuji import WujiHand

        arm, hand_device = NeroArm(channel, dry_run=not send), WujiHand(config.joints, dry_run=not send)
        T_base_frame = T_base_camera if T_base_camera is not None else np.eye(4)
    safety = Safety(
        Limits(
            config.lower,
            config.upper,
            max_joint_step=2 * limits.joint_rad_s * limits.dt,
            workspace_min=np.array([-1.5, -1.5, -1.5]),
            workspace_max=np.array([1.5, 1.5, 1.5]),
            max_linear_step=2 * max(limits.linear_m_s, limits.lift_m_s) * limits.dt,
        ),
        [arm, hand_device],
    )
    for dev in {id(arm): arm, id(hand_device): hand_device}.values():
        dev.connect()
    report = execute(plan, hand_device, arm, safety, T_base_frame, realtime=send and robot != "sim")
    output.mkdir(parents=True, exist_ok=True)
    save_prediction(
        output / "prediction", prediction, frame, {"checkpoint": str(checkpoint), "samples": samples}
    )
    write_robot_grasps(output / "robot_grasps.npz", retargeted, source=str(rgbd))
    plan_header = {"format": "hug.plan", "version": 1, "robot": robot, "hand": config.name}
    plan_arrays = {"t": plan.t, "T_robot": plan.T_robot, "q": plan.q, "joint_names": np.array(config.joints)}
    write_npz(output / "plan.npz", plan_header, plan_arrays)
    doc = {
        "format": "hug.execution",
        "version": 1,
        "robot": robot,
        "hand": config.name,
        "dry_run": robot != "sim" and not send,
        "commands": report.commands,
        "completed": report.completed,
        "stopped_reason": report.stopped_reason,
        "duration_s": plan.duration,
        "phases": plan.phases,
        "reachable": bool(retargeted.reachable[0]),
        "tip_error_m": retargeted.tip_error_m[0].tolist(),
        "max_joint_clamp_rad": report.max_joint_clamp_rad,
        "max_position_clamp_m": report.max_position_clamp_m,
    }
    if robot == "sim":
        doc["final_palm_error_m"] = float(
            np.linalg.norm(arm.palm_pose()[:3, 3] - (T_base_frame @ plan.T_robot[-1])[:3, 3])
        )
    write_json(output / "execution.json", doc)
    mode = "dry-run" if not send and robot != "sim" else robot
    click.echo(
        f"{config.name} via {mode}: {report.commands} commands over {plan.duration:.1f} s"
        f"{'' if report.completed else ', stopped: ' + str(report.stopped_reason)} -> {output}"
    )
