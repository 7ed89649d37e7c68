"""``hug export-grasps``: grasps as other tools' inputs (smplx's MANO parameters)."""

from __future__ import annotations

from pathlib import Path

import click

from hug_grasp.cli_errors import OutputPath, reports_input_errors
from hug_grasp.errors import InputError


@click.command("export-grasps")
@click.argument("grasps_file", metavar="GRASPS", type=click.Path(path_type=Path))
@click.option(
    "--hand",
    "hand_file",
    type=click.Path(path_type=Path),
    default=None,
    help="The canonical hand (hand.npz) the grasps are of. Default: the hand of the model that "
    "hug predict runs (--checkpoint, $HUG_CHECKPOINT or the shipped one), when it is theirs.",
)
@click.option(
    "--format",
    "fmt",
    type=click.Choice(["smplx"]),
    default="smplx",
    show_default=True,
    help="smplx: global_orient, hand_pose, transl and betas for smplx.MANO(use_pca=False, "
    "flat_hand_mean=True) (docs/formats.md §3a).",
)
@click.option("--checkpoint", type=click.Path(path_type=Path), default=None, help="See --hand.")
@click.option("-o", "--output", type=OutputPath(folder=False), required=True, help="The .npz to write.")
@reports_input_errors
def export_grasps(grasps_file: Path, hand_file: Path | None, fmt: str, checkpoint: Path | None, output: Path):
    """Write a hug.grasps file's grasps as MANO parameters another tool poses directly.

    \b
    hug export-grasps hug_predict/frame/grasps.grasps.npz -o grasps.smplx.npz
    python -c "import numpy as np, smplx, torch; p = np.load('grasps.smplx.npz'); \\
        layer = smplx.MANO('MANO_RIGHT.pkl', use_pca=False, flat_hand_mean=True); \\
        out = layer(**{k: torch.from_numpy(p[k]) for k in ('global_orient', 'hand_pose', 'transl', 'betas')})"
    """
    from hug_grasp.io.canonical_hand import load_canonical_hand
    from hug_grasp.io.grasps import read_grasps
    from hug_grasp.io.mano_params import mano_params, write_mano_params
    from hug_grasp.prediction.loading import checkpoint_origin

    grasps = read_grasps(grasps_file)
    if hand_file is None:
        folder, origin = checkpoint_origin(checkpoint)
        if folder is None:
            raise InputError("--hand: expected the canonical hand of the grasps (no model ships here)")
        hand = load_canonical_hand(folder / "hand.npz")
        if grasps.hand_checksum and grasps.hand_checksum != hand.checksum:
            raise InputError(
                f"--hand: {grasps_file} is of hand {grasps.hand_checksum[:12]}, not of the {origin} "
                f"model's ({hand.checksum[:12]}); pass the canonical hand the grasps were made with"
            )
    else:
        hand = load_canonical_hand(hand_file)
    params = mano_params(grasps, hand)
    write_mano_params(output, params, hand_checksum=hand.checksum, source=grasps_file.name)
    click.echo(
        f"{len(params)} grasps ({params.side} hand, {params.frame} frame) as {fmt} MANO parameters "
        f"-> {output}"
    )
