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
    """Human Universal Grasping: predict natural human grasps and execute them on robot hands.

    \b
    hand-info   check and describe a canonical-hand file (hand.npz from aria2mano)
    model-info  per-module parameter counts of a model configuration, next to the paper's
    train       train the grasp model on an aria2mano dataset (torchrun -m hug_grasp.train for DDP)
    predict     K grasps for the object under a click in an RGB-D frame, with an overlay picture
    bench       predict on every HUG-Bench view and score the grasps with 'aria2mesh bench eval'
    compare     two 'hug bench' results on the same views, paired view by view (B − A ± SE)
    export-grasps  a grasps file as smplx MANO parameters (global_orient, hand_pose, transl, betas)
    retarget    MANO grasps -> Ability / WUJI (or any URDF) joint targets, wrist and pre-grasp poses
    robot-info  describe a robot hand (shipped name or config): joints, limits, couplings, tips
    sim         a robot hand executes retargeted bench grasps in MuJoCo; results as bench eval's
    execute     predict -> retarget -> plan -> run on a robot (MuJoCo, xArm + Ability, NERO + WUJI)
    """


for command in (
    hand_info,
    model_info,
    train,
    predict,
    bench,
    compare_cmd,
    export_grasps,
    retarget_cmd,
    robot_info,
    sim_cmd,
    execute_cmd,
):
    main.add_command(command)
