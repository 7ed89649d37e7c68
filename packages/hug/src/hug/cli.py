"""The ``hug`` command line: a thin layer over the library functions."""

from __future__ import annotations

from pathlib import Path

import click

from hug import __version__
from hug.errors import InputError


class CliError(click.ClickException):
    """Printed as one line, ``error: <file or field>: <what was expected>``, exit code 2."""

    exit_code = 2

    def show(self, file=None) -> None:
        click.echo(f"error: {self.format_message()}", err=True, file=file)


class _LazyGroup(click.Group):
    """Imports ``hug.train`` (torch, webdataset, the model) only when ``train`` is invoked."""

    def get_command(self, ctx: click.Context, name: str) -> click.Command | None:
        if name == "train":
            from hug.train import main as train_main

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
    train       train the grasp model on an aria2mano dataset (torchrun -m hug.train for DDP)
    """


@main.command("hand-info")
@click.argument("hand_file", type=click.Path(path_type=Path))
def hand_info(hand_file: Path) -> None:
    """Check a canonical-hand file (format, version, shapes, checksum) and describe it."""
    from hug.io.canonical_hand import describe, load_canonical_hand

    try:
        click.echo(describe(load_canonical_hand(hand_file)))
    except InputError as exc:
        raise CliError(str(exc)) from None


# Per-module counts the paper reports (notes/model.md); None where it gives none.
PAPER_COUNTS = {
    "image encoder": 86_583_552,
    "PointNeXt": 15_587_776,
    "flow transformer": 37_682_374,
}
COUNT_NOTES = {
    "image encoder": "timm's reg4 layout at 224 has no mask token and 256 (not 1 + 37x37) position rows; "
    "the weights are the same",
    "PointNeXt": "PointNeXt-B depth at width 64 (openpoints' layout: 15,259,072 with the whole "
    "decoder), decoded only to the 256-token level; the paper's count is 328,704 above the whole "
    "U-Net (one 640->512 projection?)",
}


@main.command("model-info")
@click.option(
    "--config", "config", type=click.Choice(["default", "small"]), default="default", show_default=True
)
def model_info(config: str) -> None:
    """Parameter counts per module (DINOv2 built without weights), and the paper's where known."""
    from hug.model.hug_model import HugConfig, HugModel, parameter_counts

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
