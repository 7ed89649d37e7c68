"""Options and loaders shared by several ``hug`` commands."""

from __future__ import annotations

from pathlib import Path

import click

from hug_grasp.cli_errors import CliError
from hug_grasp.errors import InputError
from hug_grasp.execution.moves import MOVES
from hug_grasp.prediction.loading import ENGINES


def parse_click(ctx: click.Context, param: click.Parameter, value: str | None) -> tuple[int, int] | None:
    if value is None:
        return None
    try:
        u, v = (int(x) for x in value.split(","))
    except ValueError:
        raise CliError(f"--click: expected U,V integer pixels, got {value!r}") from None
    return u, v


def samples_option(default: int, help: str):
    """``--samples``/``-k``: how many grasps to draw, 1..1024."""
    return click.option(
        "--samples", "-k", type=click.IntRange(1, 1024), default=default, show_default=True, help=help
    )


def search_option(help: str, default: int = 0):
    """``--search N``: how many of ``execution/moves.py``'s moves to try (0: none)."""
    return click.option(
        "--search",
        type=click.IntRange(0, len(MOVES)),
        default=default,
        show_default=True,
        metavar="N",
        help=help.replace("{moves}", str(len(MOVES))),
    )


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


def load_method(
    method: str,
    checkpoint,
    *,
    dinov2=None,
    device: str = "cpu",
    precision: str = "auto",
    mano_file: Path | None = None,
    engine: str = "auto",
    guidance: float | None = None,
):
    """``api.load_model`` for the flags: a checkpoint's model on ``engine`` sampling with
    ``guidance`` (``--guidance``), or the heuristic for ``mano_file``'s hand (``--mano``)."""
    from hug_grasp.api import load_model

    if method == "heuristic" and mano_file is None:
        raise InputError("--mano: --method heuristic needs the canonical hand (hand.npz) to grasp with")
    if method == "heuristic" and guidance is not None:
        raise InputError("--guidance: scales the model's flow; --method heuristic has none")
    try:
        return load_model(
            checkpoint,
            method=method,
            hand=mano_file,
            engine=engine,
            device=device,
            precision=precision,
            dinov2=dinov2,
            guidance=guidance,
        )
    except InputError as exc:
        if guidance is not None and str(exc).startswith("guidance "):
            raise InputError(f"--{exc}") from None
        raise


def checkpoint_options(f):
    """--checkpoint, --dinov2, --device, --precision, --engine and --guidance, shared by predict,
    bench and execute."""
    f = click.option(
        "--guidance",
        type=click.FloatRange(min=0.0),
        default=None,
        metavar="W",
        help="Classifier-free guidance scale of the flow: v(no scene) + W (v(scene) - v(no scene)); "
        "1: the conditional flow alone. Needs a model trained with model.cond_dropout > 0. "
        "Default: the checkpoint's sampling.guidance (1 when it has none).",
    )(f)
    f = click.option(
        "--engine",
        type=click.Choice(ENGINES),
        default="auto",
        show_default=True,
        help="What runs the model: numpy (CPU-sized configs on the CPU at fp32; never imports torch), "
        "torch (any config, device and precision), or auto: numpy where it can, else torch. The two "
        "draw their noise from different generators: the same --seed gives other samples.",
    )(f)
    f = click.option(
        "--precision",
        type=click.Choice(["auto", "fp32", "bf16"]),
        default="auto",
        show_default=True,
        help="The flow transformer's weights; auto: bf16 where the device "
        "computes it natively (CUDA, AVX512-BF16/AMX CPUs), else fp32.",
    )(f)
    f = click.option(
        "--device",
        default="cpu",
        show_default=True,
        help="torch device: cpu, cuda, cuda:N or mps; one this torch cannot use is an error.",
    )(f)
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


def robot_hand_option(
    dest: str = "robot", help: str = "ability, wuji, or a hug.robot_hand JSON config.", **kwargs
):
    """``--robot-hand``: which robot hand."""
    return click.option("--robot-hand", dest, help=f"The robot hand: {help}", **kwargs)
