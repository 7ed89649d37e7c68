"""The true grasps of a synthetic world's recordings as one hug.grasps file (world frame).

    python examples/value_chain/true_grasps.py WORLD -o true.grasps.npz

Each recording's ground truth (``WORLD/_gt/<id>/grasp.grasps.npz``, docs/formats.md §4a) holds
the grasp its hand closed on; replayed with ``aria2mesh bench eval`` next to the grasps
``aria2mano grasps`` recovered from the same recordings, it tells what the pipeline's error costs.
"""

from __future__ import annotations

import json
from pathlib import Path

import click
import numpy as np

from aria2mesh.io.grasps import Grasps, read_grasps, write_grasps


@click.command(context_settings={"help_option_names": ["-h", "--help"]})
@click.argument("world", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("-o", "--output", type=click.Path(path_type=Path), required=True)
def main(world: Path, output: Path) -> None:
    recordings = json.loads((world / "world.json").read_text())["recordings"]
    parts = []
    for rec_id in recordings:
        g = read_grasps(world / "_gt" / rec_id / "grasp.grasps.npz")
        g.view_id = np.array([rec_id] * len(g))
        parts.append(g)
    if not parts:
        raise click.ClickException(f"{world}: no recordings")
    grasps = Grasps.concatenate(parts)
    grasps.extra = {"source": "synthetic ground truth", "world": str(world.resolve())}
    output.parent.mkdir(parents=True, exist_ok=True)
    write_grasps(grasps, output)
    click.echo(f"wrote {len(grasps)} true grasps of {len(recordings)} recordings to {output}")


if __name__ == "__main__":
    main()
