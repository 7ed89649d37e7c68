"""The ``hug`` command line: one module per command group, each command a few lines over a
library function, every input error reported by one decorator (``cli_errors``)."""

from __future__ import annotations

import click

from hug_grasp import __version__
from hug_grasp.cli.export import export_grasps
from hug_grasp.cli.info import hand_info, model_info, robot_info
from hug_grasp.cli.predict import bench, compare_cmd, predict
from hug_grasp.cli.robot import execute_cmd, retarget_cmd, sim_cmd
from hug_grasp.cli.train import main as train
from hug_grasp.cli_errors import OneLineGroup


@click.group(
    cls=OneLineGroup,
    context_settings={"help_option_names": ["-h", "--help"]},
    epilog="Run 'hug COMMAND --help' for the options of each command.",
)
@click.version_option(__version__, prog_name="hug")
def main() -> None:
    """Human Universal Grasping: predict natural human grasps and execute them on robot hands."""


# Each command with its line in the group's help, in the order listed there.
COMMANDS = [
    (hand_info, "check and describe a canonical-hand file (hand.npz from aria2mano)"),
    (model_info, "per-module parameter counts of a model configuration, next to the paper's"),
    (train, "train the grasp model on an aria2mano dataset (torchrun -m hug_grasp.train for DDP)"),
    (predict, "K grasps for the object under a click in an RGB-D frame, with an overlay picture"),
    (bench, "predict on every HUG-Bench view and score the grasps with 'aria2mesh bench eval'"),
    (compare_cmd, "two 'hug bench' results on the same views, paired view by view (B − A ± SE)"),
    (export_grasps, "a grasps file as smplx MANO parameters (global_orient, hand_pose, transl, betas)"),
    (retarget_cmd, "MANO grasps -> Ability / WUJI (or any URDF) joint targets, wrist and pre-grasp poses"),
    (robot_info, "describe a robot hand (shipped name or config): joints, limits, couplings, tips"),
    (sim_cmd, "a robot hand executes retargeted bench grasps in MuJoCo; results as bench eval's"),
    (execute_cmd, "predict -> retarget -> plan -> run on a robot (MuJoCo, xArm + Ability, NERO + WUJI)"),
]
for command, summary in COMMANDS:
    command.short_help = summary
    main.add_command(command)
