"""Does a model read its inputs? Its grasps for different objects under the same noise, against
its grasps for one object under different noise.

For every (view, clicked object) of a benchmark split, K grasps are drawn with the same seed, so
sample k of every click starts from the same noise. Two spreads of the wrist relative to the
query point (cm) and of the approach direction (the wrist-to-middle-knuckle direction, degrees):
- across clicks: for each sample index k, the spread over the clicks, averaged over k;
- across noise: for each click, the spread over its K samples, averaged over the clicks.
Each is measured in two frames: the camera's, and the view's gravity frame
(``hug_grasp.data.samples.gravity_rotation``: z up, x from the camera to the query), the frames
of the two kinds of model. A model that ignores the scene gives the same grasp in its own frame
for every object (across clicks ≈ 0 there); one that reads it moves its grasps with the object.

    python examples/value_chain/conditioning.py BENCH CHECKPOINT... [--split val] [-k 8]
        [--guidance W]... [--json OUT]

With ``--guidance`` (repeatable; models trained with condition dropout) each checkpoint is
measured at each scale, named ``CHECKPOINT@W``.
"""

from __future__ import annotations

import json
from pathlib import Path

import click
import numpy as np

from hug_grasp.api import load_model
from hug_grasp.data.samples import gravity_rotation
from hug_grasp.io.bench import read_bench
from hug_grasp.io.rgbd_frame import read_rgbd_frame
from hug_grasp.prediction.frame import predict_frame


def spreads(wrists: np.ndarray, approach: np.ndarray) -> dict:
    """(C clicks, K samples, 3) relative wrists (m) and unit approaches -> the two spreads."""

    def position_cm(x: np.ndarray, axis: int) -> float:  # RMS distance to the mean along axis
        return float(100 * np.sqrt(((x - x.mean(axis, keepdims=True)) ** 2).sum(-1).mean()))

    def angle_deg(a: np.ndarray, axis: int) -> float:  # mean angle to the mean direction
        mean = a.mean(axis, keepdims=True)
        mean /= np.linalg.norm(mean, axis=-1, keepdims=True)
        return float(np.degrees(np.arccos(np.clip((a * mean).sum(-1), -1, 1))).mean())

    return {
        "wrist_cm": {"across_clicks": position_cm(wrists, 0), "across_noise": position_cm(wrists, 1)},
        "approach_deg": {"across_clicks": angle_deg(approach, 0), "across_noise": angle_deg(approach, 1)},
    }


@click.command()
@click.argument("bench", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.argument("checkpoints", nargs=-1, type=click.Path(path_type=Path))
@click.option("--split", type=click.Choice(["val", "test"]), default="val", show_default=True)
@click.option("-k", "samples", type=click.IntRange(2), default=8, show_default=True)
@click.option("--heuristic", is_flag=True, help="Also measure the heuristic (the benchmark's hand).")
@click.option(
    "--guidance",
    "scales",
    type=click.FloatRange(min=0.0),
    multiple=True,
    help="Guidance scales to measure each checkpoint at (default: the checkpoint's own).",
)
@click.option("--json", "json_out", type=click.Path(path_type=Path), default=None)
def main(
    bench: Path,
    checkpoints: tuple[Path, ...],
    split: str,
    samples: int,
    heuristic: bool,
    scales: tuple[float, ...],
    json_out,
) -> None:
    doc = read_bench(bench)
    split_of = {o["name"]: o["split"] for o in doc["objects"]}
    frames = [read_rgbd_frame(bench / v["file"]) for v in doc["views"]]
    clicks = [(f, c) for f in frames for name, c in f.clicks.items() if split_of.get(name) == split]
    models = {
        str(c) if w is None else f"{c}@{w:g}": load_model(c, engine="numpy", guidance=w)
        for c in checkpoints
        for w in (scales or (None,))
    }
    if heuristic:
        models["heuristic"] = load_model(method="heuristic", hand=bench / "hand.npz")
    report = {}
    for name, model in models.items():
        by_frame = {"camera": ([], []), "gravity": ([], [])}
        for frame, click_uv in clicks:
            # benchmark clicks come from object masks: no support check (as hug bench)
            p = predict_frame(model.predictor, frame, click_uv, samples=samples, seed=0, check_support=False)
            g = p.grasps
            rel = g.wrist_position - p.query_point
            a = g.landmarks[:, 9] - g.wrist_position
            a /= np.linalg.norm(a, axis=1, keepdims=True)
            R = gravity_rotation(frame.T_world_camera[2, :3], p.query_point)
            for frame_name, turn in (("camera", np.eye(3)), ("gravity", R)):
                by_frame[frame_name][0].append(rel @ turn.T)
                by_frame[frame_name][1].append(a @ turn.T)
        report[name] = {"clicks": len(clicks), "k": samples}
        for frame_name, (wrists, approach) in by_frame.items():
            s = report[name][frame_name] = spreads(np.stack(wrists), np.stack(approach))
            click.echo(
                f"{name}, {frame_name} frame: wrist {s['wrist_cm']['across_clicks']:.1f} cm across clicks, "
                f"{s['wrist_cm']['across_noise']:.1f} cm across noise; approach "
                f"{s['approach_deg']['across_clicks']:.1f}° across clicks, "
                f"{s['approach_deg']['across_noise']:.1f}° across noise ({len(clicks)} clicks, K = {samples})"
            )
    if json_out:
        Path(json_out).write_text(json.dumps(report, indent=2) + "\n")


if __name__ == "__main__":
    main()
