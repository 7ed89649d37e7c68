"""``hug predict``, ``hug bench`` and ``hug compare``: grasps from RGB-D frames, scored on a
benchmark, and two scorings compared."""

from __future__ import annotations

from pathlib import Path

import click

from hug_grasp.cli.options import (
    checkpoint_options,
    load_method,
    method_option,
    parse_click,
    samples_option,
)
from hug_grasp.cli_errors import OutputPath, reports_input_errors
from hug_grasp.errors import InputError


@click.command("predict")
@click.option(
    "--rgbd",
    "rgbd",
    type=click.Path(path_type=Path),
    required=True,
    help="RGB-D frame npz: rgb (H,W,3) uint8, depth (H,W) float metres, K (3,3).",
)
@click.option(
    "--click",
    "click_uv",
    callback=parse_click,
    default=None,
    metavar="U,V",
    help="Pixel on the object to grasp (column,row).",
)
@click.option("--object", "object_name", default=None, help="Use the frame header's click for this object.")
@method_option
@click.option(
    "--mano",
    "mano_file",
    type=click.Path(path_type=Path),
    default=None,
    help="With --method heuristic: the canonical hand (hand.npz) to grasp with.",
)
@checkpoint_options
@samples_option(16, "Grasps to sample (one batch).")
@click.option(
    "--steps", type=click.IntRange(1), default=50, show_default=True, help="Euler steps of the flow."
)
@click.option(
    "--seed",
    type=click.IntRange(0),
    default=0,
    show_default=True,
    help="Seed of the point sampling and the flow's noise.",
)
@click.option(
    "--rank/--no-rank",
    default=True,
    show_default=True,
    help="Order the grasps best first by the geometric score (how near the palm comes to the clicked "
    "object's observed points), or keep sampling order.",
)
@click.option(
    "--verify",
    is_flag=True,
    help="Then run every sample by the benchmark's protocol on the clicked object as the frame "
    "sees it (its points completed into a convex hull on the table) and put those that lift it "
    "first, shallowest in it first; prediction.json says which lifted (OUT/verify/: the baked "
    "hand, the estimate, aria2mesh's results). Needs aria2mesh (pip install 'hug-grasp[bench]').",
)
@click.option(
    "--workers",
    type=click.IntRange(1),
    default=1,
    show_default=True,
    help="With --verify: aria2mesh eval workers.",
)
@click.option(
    "-o",
    "--output",
    type=OutputPath(folder=True),
    default=None,
    help="Output folder [default: hug_predict/<frame name>].",
)
@reports_input_errors
def predict(
    *,
    rgbd: Path,
    click_uv: tuple[int, int] | None,
    object_name: str | None,
    method: str,
    mano_file: Path | None,
    checkpoint: Path | None,
    dinov2: Path | None,
    device: str,
    precision: str,
    engine: str,
    guidance: float | None,
    samples: int,
    steps: int,
    seed: int,
    rank: bool,
    verify: bool,
    workers: int,
    output: Path | None,
) -> None:
    """Predict K grasps for the object under --click in an RGB-D frame.

    Writes OUT/grasps.grasps.npz (hug.grasps, camera frame), OUT/prediction.json (scores,
    distances, timings; with --verify, which sample lifted the observed object),
    OUT/overlay.png (the hands drawn on the image) and OUT/view3d.png (with the point cloud).
    """
    from hug_grasp.io.rgbd_frame import read_rgbd_frame

    if verify:
        from hug_grasp.evaluation.aria2mesh import aria2mesh_command

        aria2mesh_command()  # before any work: an InputError naming the extra when missing
    frame = read_rgbd_frame(rgbd)
    if click_uv is None:
        if object_name is None:
            raise InputError("--click: expected U,V (or --object NAME with a click in the frame's header)")
        if object_name not in frame.clicks:
            raise InputError(
                f"--object {object_name}: not among the clicks of {rgbd} "
                f"({', '.join(frame.clicks) or 'none'})"
            )
        click_uv = frame.clicks[object_name]
    model = load_method(
        method,
        checkpoint,
        dinov2=dinov2,
        device=device,
        precision=precision,
        mano_file=mano_file,
        engine=engine,
        guidance=guidance,
    )
    out = output or Path("hug_predict") / rgbd.stem
    prediction = model.predict_frame(
        frame, click_uv, k=samples, steps=steps, seed=seed, rank=rank, verify=verify, workers=workers,
        work=out / "verify",
    )  # fmt: skip
    verified = ""
    if verify:
        v = prediction.meta["verify"]
        verified = (
            f"; {v['reason']}, not verified"
            if "reason" in v
            else f"; {v['lifted']} of {samples} lift the observed object in simulation, first "
            + ("lifts" if v["lifted"] else "does not")
        )
    summary = prediction.save(out)
    best = summary["grasps"][0]
    click.echo(
        f"{samples} grasps in {summary['timing_s']['total']:.2f} s, first wrist "
        f"{best['wrist_to_query_m'] * 100:.1f} cm from the query point{verified} -> {out}"
    )


@click.command("bench")
@click.option(
    "--bench",
    "bench",
    type=click.Path(path_type=Path),
    required=True,
    help="A HUG-Bench folder from 'aria2mesh bench build'.",
)
@method_option
@checkpoint_options
@click.option(
    "--split",
    type=click.Choice(["val", "test", "all"]),
    default="val",
    show_default=True,
    help="Predict for and score the benchmark's objects of this split.",
)
@samples_option(4, "Grasps per object and view.")
@click.option(
    "--keep",
    type=click.IntRange(1),
    default=None,
    help="Score only the KEEP best of the samples by the geometric ranking against the view's depth "
    "(1: the grasp a robot would execute). Default: every sample, in sampling order.",
)
@click.option(
    "--steps", type=click.IntRange(1), default=50, show_default=True, help="Euler steps of the flow."
)
@click.option(
    "--seed",
    type=click.IntRange(0),
    default=0,
    show_default=True,
    help="Sampling seed: the k-th (view, clicked object) of the split is sampled with SEED + k.",
)
@click.option(
    "--draws",
    type=click.IntRange(1, 64),
    default=1,
    show_default=True,
    help="Repeat with seeds SEED, SEED+1, ... and report the mean SR over the draws, each draw's "
    "SR and the SE over views (OUT/draws.json), since one draw's SR moves with its noise.",
)
@click.option(
    "--verify",
    is_flag=True,
    help="With --keep: first run every ranked sample by the protocol on the object as its view sees "
    "it (the clicked object's points completed into a convex hull) and put those that lift it "
    "first, shallowest in it first (OUT/verify/: that benchmark and its results). Needs "
    "aria2mesh, as the scoring does.",
)
@click.option(
    "--workers", type=click.IntRange(1), default=1, show_default=True, help="aria2mesh eval workers."
)
@click.option("-o", "--output", type=OutputPath(folder=True), required=True, help="Results folder.")
@reports_input_errors
def bench(
    *,
    bench: Path,
    method: str,
    checkpoint: Path | None,
    dinov2: Path | None,
    device: str,
    precision: str,
    engine: str,
    guidance: float | None,
    split: str,
    samples: int,
    keep: int | None,
    steps: int,
    seed: int,
    draws: int,
    verify: bool,
    workers: int,
    output: Path,
) -> None:
    """Predict grasps on every view of a benchmark and evaluate them with 'aria2mesh bench eval'.

    Writes OUT/predicted.grasps.npz (world frame) and aria2mesh's OUT/results.json, report.md
    and plot; with --draws, OUT/draws.json too.
    """
    from hug_grasp.evaluation.bench import run_bench

    model = load_method(
        method,
        checkpoint,
        dinov2=dinov2,
        device=device,
        precision=precision,
        mano_file=bench / "hand.npz",
        engine=engine,
        guidance=guidance,
    )
    table = run_bench(
        model.predictor,
        bench,
        output,
        split=split,
        samples=samples,
        steps=steps,
        seed=seed,
        workers=workers,
        keep=keep,
        draws=draws,
        verify=verify,
        produced_by={"method": method, **model.checkpoint, "engine": type(model.predictor).__name__},
    )
    sr = table.get("success_rate_pct", {})
    spread = ""
    if "draws" in table:
        d = table["draws"]
        per_draw = ", ".join(f"{v:.1f}" for v in d["success_rate_pct_per_draw"])
        se_views = d["success_rate_pct"]["se_over_views"]
        spread = f" (mean of {draws} draws: {per_draw}; ± {se_views:.1f} over views)"
    click.echo(
        f"SR {sr.get('mean') or 0:.1f} ± {sr.get('se') or 0:.1f} % over {table.get('grasps', 0)} grasps"
        f"{spread}, "
        f"{table.get('objects_with_success', 0)}/{table.get('objects', 0)} objects with a success -> {output}"
    )


@click.command("compare")
@click.argument("a", type=click.Path(path_type=Path, file_okay=False))
@click.argument("b", type=click.Path(path_type=Path, file_okay=False))
@click.option(
    "--json",
    "json_out",
    type=OutputPath(folder=False),
    default=None,
    help="Also write the comparison to this JSON file.",
)
@reports_input_errors
def compare_cmd(a: Path, b: Path, json_out: Path | None) -> None:
    """Compare two 'hug bench' results folders (A, B) on the same views, view by view.

    Each (view, object) pair's success is averaged over its samples and draws in each folder;
    the difference B − A is averaged over the pairs, with its SE over them. Views that are hard
    for both cancel, so this SE is smaller than either SR's: it is the one to quote when saying
    that B beats A.
    """
    from hug_grasp.evaluation.compare import compare
    from hug_grasp.io.atomic import write_json

    result = compare(a, b)
    for key, name in (("success", "SR"), ("strict_success", "strict SR")):
        r = result[key]
        d = r["b_minus_a_points"]
        click.echo(
            f"{name:9s}  A {r['a_pct']['mean']:5.1f} ± {r['a_pct']['se']:.1f} %   "
            f"B {r['b_pct']['mean']:5.1f} ± {r['b_pct']['se']:.1f} %   "
            f"B − A {d['mean']:+.1f} ± {d['se']:.1f} points over {result['views']} views "
            f"(B better on {r['b_better']}, worse on {r['b_worse']}, equal on {r['equal']})"
        )
    if json_out is not None:
        write_json(json_out, result)
