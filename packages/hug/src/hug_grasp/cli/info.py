"""``hug hand-info``, ``hug model-info``, ``hug robot-info``: describe inputs."""

from __future__ import annotations

from pathlib import Path

import click
import numpy as np

from hug_grasp.cli_errors import reports_input_errors


@click.command("hand-info")
@click.argument("hand_file", type=click.Path(path_type=Path))
@reports_input_errors
def hand_info(hand_file: Path) -> None:
    """Check a canonical-hand file (format, version, shapes, checksum) and describe it."""
    from hug_grasp.io.canonical_hand import describe, load_canonical_hand

    click.echo(describe(load_canonical_hand(hand_file)))


@click.command("model-info")
@click.option(
    "--config",
    "config",
    default="default",
    show_default=True,
    help="The model config to count: a name `hug train --config` takes (default: the paper's "
    "model, compared with its counts; small; a shipped config such as "
    "shape_percentiles_gravity_click_groups) or a hug.train_config file.",
)
@reports_input_errors
def model_info(config: str) -> None:
    """Parameter counts per module (DINOv2 built without weights), and the paper's where known."""
    from hug_grasp.model.hug_model import HugModel, parameter_counts
    from hug_grasp.model.paper import COUNT_NOTES, PAPER_COUNTS
    from hug_grasp.training.configs import load_config

    cfg, _, _ = load_config(config)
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


@click.command("robot-info")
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
    tips = hand.points(np.array([c.open]), list(c.tip_links.values()))[0] * 1000
    for (finger, link), p in zip(c.tip_links.items(), tips, strict=True):
        click.echo(f"  tip {finger:7s} {link:18s} at ({p[0]:+.1f}, {p[1]:+.1f}, {p[2]:+.1f}) mm (open pose)")
