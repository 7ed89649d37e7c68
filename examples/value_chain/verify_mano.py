"""Would simulating the MANO samples on the observed object pick better ones? A measurement.

`hug execute` simulates its robot-hand candidates on the object as the frame sees it and runs
the first that lifts it (`hug_grasp.execution.verify`). `hug bench` scores MANO grasps, and hug
has no simulation of the MANO hand of its own (the protocol is aria2mesh's). This script asks
what the same choice would give the MANO hand: for every view, the clicked object's completed
hull (`hug_grasp.execution.observed_object`) is written as an object MJCF, aria2mesh's protocol
(`aria2mesh.bench.protocol.GraspSim`, the bench's `sim_hand/`) runs the K ranked samples on it,
and the policy takes the first that lifts it, else the best-ranked one. Its SR is scored on the
true objects by the K samples' own `hug bench` records. An experiment script using both
packages; neither package imports the other.

    python verify_mano.py BENCH --results K16 [--json OUT.json]

K16: `hug bench --bench BENCH --split S -k 16 --keep 16 -o K16` (every sample scored, ranked).
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import click
import numpy as np
from execute_policy import observed
from tqdm import tqdm

from aria2mesh.bench.protocol import GraspSim, ProtocolParams
from aria2mesh.io.canonical_hand import load_canonical_hand
from hug_grasp.execution.observed_object import ObservedObject, observe_object
from hug_grasp.execution.verify import VerifyParams
from hug_grasp.io.bench import read_bench
from hug_grasp.io.grasps import read_grasps
from hug_grasp.io.rgbd_frame import read_rgbd_frame


def object_xml(observed_object: ObservedObject, p: VerifyParams | None = None) -> str:
    """The estimate as a one-body MJCF, with `hug execute`'s density and contact."""
    p = p or VerifyParams()
    vertices = " ".join(f"{x:.6f}" for x in observed_object.vertices_support.ravel())
    join = lambda values: " ".join(str(v) for v in values)
    return (
        '<mujoco><option timestep="0.002" cone="elliptic" impratio="10" integrator="implicitfast"/>'
        f'<asset><mesh name="observed" vertex="{vertices}"/></asset>'
        '<worldbody><body name="observed"><freejoint/>'
        f'<geom type="mesh" mesh="observed" density="{p.density_kg_m3}" condim="4" '
        f'friction="{join(p.friction)}" solref="{join(p.solref)}" solimp="{join(p.solimp)}" '
        f'margin="{p.margin_m}"/></body></worldbody></mujoco>'
    )


def mean_se(x) -> tuple[float, float]:
    x = np.asarray(x, float)
    return float(100 * x.mean()), float(100 * x.std(ddof=1) / np.sqrt(len(x)))


@click.command()
@click.argument("bench", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--results", "results_dir", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--json", "json_out", type=click.Path(path_type=Path), default=None)
def main(bench: Path, results_dir: Path, json_out: Path | None) -> None:
    doc = read_bench(bench)
    params, hand = ProtocolParams(**doc["protocol"]), load_canonical_hand(bench / "hand.npz")
    grasps = read_grasps(results_dir / "predicted.grasps.npz")
    records = {r["grasp"]: r for r in json.loads((results_dir / "results.json").read_text())["grasps"]}
    clicks = {(v["file"], n): tuple(c) for v in doc["views"] for n, c in v["clicks"].items()}
    pairs: dict[tuple[str, str], list[int]] = {}
    for k in sorted(records):
        pairs.setdefault((str(grasps.view_id[k]), str(grasps.object_id[k])), []).append(k)
    chosen, tried_holds, true_holds = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        xml = Path(tmp) / "object.xml"
        for (file, name), rows in tqdm(pairs.items(), desc="views"):
            frame = read_rgbd_frame(bench / file)
            support, points = observed(frame, clicks[(file, name)])
            success = np.array([records[k]["success"] for k in rows], bool)
            strict = np.array([records[k]["strict_success"] for k in rows], bool)
            row = 0
            if points is not None:
                estimate = observe_object(points, support)
                xml.write_text(object_xml(estimate))
                sim = GraspSim(xml, bench / "sim_hand", hand, params)
                T = sim.object_rest_pose @ estimate.T_support_camera @ np.linalg.inv(frame.T_world_camera)
                outcomes = sim.run(
                    grasps.wrist_position[rows] @ T[:3, :3].T + T[:3, 3],
                    T[:3, :3] @ grasps.wrist_rotation[rows],
                    grasps.finger_rotations[rows],
                    hand["palm_axes"],
                )
                holds = np.array([o.success for o in outcomes], bool)
                tried_holds += list(holds)
                true_holds += list(success)
                row = int(np.flatnonzero(holds)[0]) if holds.any() else 0
            chosen.append((success[0], strict[0], success[row], strict[row], success.any()))
    x = np.array(chosen, float)
    table = {
        "views": len(x),
        "best_ranked": mean_se(x[:, 0]),
        "best_ranked_strict": mean_se(x[:, 1]),
        "verified": mean_se(x[:, 2]),
        "verified_strict": mean_se(x[:, 3]),
        "paired": mean_se(x[:, 2] - x[:, 0]),
        "any": mean_se(x[:, 4]),
    }
    e, t = np.array(tried_holds, bool), np.array(true_holds, bool)
    table["holds_given_verified"] = float(t[e].mean()) if e.any() else None
    table["holds_given_not_verified"] = float(t[~e].mean()) if (~e).any() else None
    for key, value in table.items():
        click.echo(f"{key:26s} {value}")
    if json_out is not None:
        json_out.write_text(json.dumps(table, indent=2) + "\n")


if __name__ == "__main__":
    main()
