"""The ``aria2mano`` command line: one module per command group, each command a few lines over a
library function, every input error reported by one decorator (``cli_errors``)."""

from __future__ import annotations

import click

from aria2mano import __version__
from aria2mano.cli.hand import hand
from aria2mano.cli.options import parse_beta
from aria2mano.cli.pipeline import approve, export, grasps, process, review
from aria2mano.cli.recordings import extract_cmd, frame, validate
from aria2mano.cli_errors import OneLineGroup

__all__ = ["main", "parse_beta"]


@click.group(
    cls=OneLineGroup,
    context_settings={"help_option_names": ["-h", "--help"]},
    epilog="Run 'aria2mano COMMAND --help' for the options of each command.",
)
@click.version_option(__version__, prog_name="aria2mano")
def main() -> None:
    """Egocentric Aria recordings -> a dataset of MANO hand grasps."""


# Each command with its line in the group's help, in the order listed there.
COMMANDS = [
    (extract_cmd, "an Aria VRS file (+ MPS folder) -> an extracted recording"),
    (validate, "check extracted recordings against the recording format"),
    (process, "recordings -> depth, masks, grasp frame, MANO fit (resumable stages)"),
    (review, "a local web page to check, correct and approve processed recordings"),
    (approve, "record the review decision of a processed recording"),
    (export, "processed recordings -> sharded dataset"),
    (grasps, "processed recordings -> their recovered grasps (hug.grasps), e.g. for the oracle"),
    (frame, "one processed frame -> an RGB-D frame npz for 'hug predict --rgbd'"),
    (hand, "the MANO hand model: export the canonical hand file, draw posed hands"),
]
for command, summary in COMMANDS:
    command.short_help = summary
    main.add_command(command)
