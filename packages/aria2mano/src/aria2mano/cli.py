"""The ``aria2mano`` command line: a thin layer over the library functions."""

from __future__ import annotations

from pathlib import Path

import click
import numpy as np

from aria2mano import __version__
from aria2mano.cli_errors import CliError, reports_input_errors
from aria2mano.errors import InputError


def parse_beta(text: str | None) -> np.ndarray | None:
    """'0.1,0,-0.5,...' (10 numbers) -> (10,) array; None keeps the model's default."""
    if text is None:
        return None
    try:
        values = [float(v) for v in text.replace(" ", "").split(",") if v != ""]
    except ValueError:
        raise InputError(f"--beta: expected 10 comma-separated numbers, got {text!r}") from None
    if len(values) != 10:
        raise InputError(f"--beta: expected 10 values, got {len(values)}")
    beta = np.array(values)
    if not np.all(np.isfinite(beta)):
        raise InputError("--beta: contains NaN or infinite values")
    return beta


@click.group(
    context_settings={"help_option_names": ["-h", "--help"]},
    epilog="Run 'aria2mano COMMAND --help' for the options of each command.",
)
@click.version_option(__version__, prog_name="aria2mano")
def main() -> None:
    """Egocentric Aria recordings -> a dataset of MANO hand grasps.

    \b
    extract   an Aria VRS file (+ MPS folder) -> an extracted recording
    validate  check extracted recordings against the recording format
    process   recordings -> depth, masks, grasp frame, MANO fit (resumable stages)
    review    a local web page to check, correct and approve processed recordings
    approve   record the review decision of a processed recording
    export    processed recordings -> sharded dataset
    grasps    processed recordings -> their recovered grasps (hug.grasps), e.g. for the oracle
    frame     one processed frame -> an RGB-D frame npz for 'hug predict --rgbd'
    hand      the MANO hand model: export the canonical hand file, draw posed hands
    """


@main.command("validate")
@click.argument("recordings", nargs=-1, required=True, type=click.Path(path_type=Path))
def validate(recordings: tuple[Path, ...]) -> None:
    """Check extracted recording folders (docs/formats.md §4): layout, calibrations, frames,
    trajectory and hand-tracking CSVs. Prints one line per recording; exit code 2 if any fails."""
    from aria2mano.io.recording import read_recording

    failed = 0
    for path in recordings:
        try:
            rec = read_recording(path)
        except InputError as exc:
            click.echo(f"FAIL {path}: {exc}", err=True)
            failed += 1
            continue
        frames = ", ".join(f"{s.label} {len(s.files)}" for s in rec.cameras.values())
        click.echo(f"ok   {path}: {rec.id} ({rec.device}; {frames})")
    if failed:
        raise CliError(f"{failed} of {len(recordings)} recordings failed validation")


_mano_dir = click.option(
    "--mano-dir",
    type=click.Path(path_type=Path),
    default=None,
    help="Folder with the licensed MANO_RIGHT.pkl / MANO_LEFT.pkl (default: $MANO_DIR, "
    "else the open surrogate hand shipped with aria2mano).",
)


def _shard(text: str | None) -> tuple[int, int]:
    if text is None:
        return 0, 1
    try:
        i, n = (int(x) for x in text.split("/"))
    except ValueError:
        raise CliError(f"--shard: expected i/n, got {text!r}") from None
    if not 0 <= i < n:
        raise CliError(f"--shard: expected 0 <= i < n, got {text!r}")
    return i, n


@main.command("extract")
@click.argument("vrs", type=click.Path(path_type=Path))
@click.option(
    "--mps",
    type=click.Path(exists=True, file_okay=False, path_type=Path),
    default=None,
    help="MPS output folder (slam/, hand_tracking/); without it the on-device VIO and hand "
    "tracking streams are used.",
)
@click.option("-o", "--output", type=click.Path(path_type=Path), required=True, help="Recording folder.")
@click.option("--location", default="", help="Location tag (used for dataset splits).")
@click.option(
    "--id",
    "rec_id",
    default=None,
    help="The recording's id (WORK/<id>, dataset keys) [default: <parent folder>-<file stem>, as "
    "public datasets name every file video.vrs or recording.vrs].",
)
@reports_input_errors
def extract_cmd(vrs: Path, mps: Path | None, output: Path, location: str, rec_id: str | None) -> None:
    """An Aria VRS file (+ MPS) -> an extracted recording folder (needs aria2mano[aria])."""
    from aria2mano.io.recording import read_recording
    from aria2mano.io.vrs import extract

    extract(vrs, output, mps, location, rec_id=rec_id)
    rec = read_recording(output)
    frames = ", ".join(f"{s.label} {len(s.files)}" for s in rec.cameras.values())
    click.echo(f"wrote {output}: {rec.id} ({frames})")


@main.command("process")
@click.argument("recordings", nargs=-1, required=True, type=click.Path(path_type=Path))
@click.option(
    "--work",
    type=click.Path(path_type=Path),
    default=Path("work"),
    show_default=True,
    help="Stage outputs go to WORK/<recording_id>/<stage>/.",
)
@click.option(
    "--prompts",
    type=click.Path(exists=True, path_type=Path),
    default=None,
    help="Object prompts: one file, or a folder of <recording_id>.json files.",
)
@click.option(
    "--locator-url",
    default=None,
    metavar="URL",
    help="Ask this pointing service (e.g. a VLM) for prompts where none are given. Off by default.",
)
@click.option(
    "--workers", type=click.IntRange(1), default=1, show_default=True, help="Recordings in parallel."
)
@click.option("--shard", default=None, metavar="i/n", help="Process only recordings with index % n == i.")
@click.option(
    "--force",
    type=click.Choice(["depth", "prompts", "masks", "grasp_frame", "mano_fit"]),
    default=None,
    help="Rerun from this stage on, even if finished.",
)
@_mano_dir
@click.option(
    "--beta", default=None, help="The canonical hand's 10 shape values, comma-separated (default 0)."
)
@reports_input_errors
def process(
    recordings: tuple[Path, ...],
    work: Path,
    prompts: Path | None,
    locator_url: str | None,
    workers: int,
    shard: str | None,
    force: str | None,
    mano_dir: Path | None,
    beta: str | None,
) -> None:
    """Run the stages depth -> prompts -> masks -> grasp_frame -> mano_fit -> review on each
    recording. Finished stages are skipped; a recording that fails or is rejected stops with its
    reason in WORK/<id>/<stage>/status.json and the others go on.

    Exit code 0 when every recording is done, 1 when some were rejected (their data does not
    allow a grasp, e.g. no stable hold) and none failed, 2 when any failed (bad input)."""
    from aria2mano.pipeline.process import ProcessConfig, process_all

    betas = parse_beta(beta)
    cfg = ProcessConfig(
        work=work,
        prompts=prompts,
        locator_url=locator_url,
        mano_dir=None if mano_dir is None else str(mano_dir),
        betas=tuple(float(b) for b in (np.zeros(10) if betas is None else betas)),
        force=force,
    )
    results = process_all(list(recordings), cfg, workers=workers, shard=_shard(shard))
    failed = rejected = 0
    for r in results:
        if r["state"] == "done":
            click.echo(f"done     {r['recording']}")
        else:
            failed += r["state"] == "failed"
            rejected += r["state"] != "failed"
            why = r.get("reason") or r.get("error")
            click.echo(f"{r['state']:<8} {r['recording']}: {r.get('stage', 'read')}: {why}")
    counts = f"{len(results) - failed - rejected} of {len(results)} recordings done, {rejected} rejected"
    if failed:
        raise CliError(f"{counts}, {failed} failed (see their status.json)")
    if rejected:
        click.echo(f"warning: {counts} (see their status.json)", err=True)
        raise SystemExit(1)


@main.command("review")
@click.argument("work", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--host", default="127.0.0.1", show_default=True, help="Address to bind (keep it local).")
@click.option("--port", type=click.IntRange(0, 65535), default=8765, show_default=True)
@click.option(
    "--prompts",
    type=click.Path(exists=True, path_type=Path),
    default=None,
    help="The prompts process used (stages rerun with them unless the review changed them).",
)
@_mano_dir
@click.option("--beta", default=None, help="The canonical hand's shape (must match process).")
@reports_input_errors
def review(
    work: Path, host: str, port: int, prompts: Path | None, mano_dir: Path | None, beta: str | None
) -> None:
    """Serve a local page to step through processed recordings (WORK/<id>), add or remove
    object points and re-propagate the mask, pick the grasp frame, and approve or mark "no
    stable grasp". Only WORK's data is served; stop with Ctrl-C."""
    from aria2mano.pipeline.process import ProcessConfig
    from aria2mano.review.server import ReviewApp, make_server

    betas = parse_beta(beta)
    cfg = ProcessConfig(
        work=work,
        prompts=prompts,
        mano_dir=None if mano_dir is None else str(mano_dir),
        betas=tuple(float(b) for b in (np.zeros(10) if betas is None else betas)),
    )
    server = make_server(ReviewApp(work, cfg), host, port)
    if host not in ("127.0.0.1", "localhost", "::1"):
        click.echo(f"warning: serving {work} on {host}, reachable from other machines", err=True)
    click.echo(f"review {work} at http://{host}:{server.server_address[1]}/  (Ctrl-C stops)")
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()


@main.command("approve")
@click.argument("works", nargs=-1, required=True, type=click.Path(exists=True, path_type=Path))
@click.option(
    "--decision", type=click.Choice(["accept", "reject", "pending"]), default="accept", show_default=True
)
@click.option("--reviewer", default=None)
@click.option("--notes", default="")
@reports_input_errors
def approve(works: tuple[Path, ...], decision: str, reviewer: str | None, notes: str) -> None:
    """Record the review decision of processed recordings (WORK/<recording_id> folders);
    export takes only accepted ones."""
    from aria2mano.pipeline.process import set_review

    for w in works:
        set_review(w, decision, reviewer, notes)
        click.echo(f"{decision:<8} {w}")


@main.command("frame")
@click.argument("work", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--camera", default="camera-rgb", show_default=True, help="camera-rgb or a gray camera label.")
@click.option(
    "--index", type=click.IntRange(0), default=None, help="Frame index [default: the prompted frame]."
)
@click.option("-o", "--output", type=click.Path(path_type=Path), required=True, help="Output .npz file.")
@reports_input_errors
def frame(work: Path, camera: str, index: int | None, output: Path) -> None:
    """Write one processed frame (undistorted image, stereo depth, K, pose, prompt clicks) as a
    hug.rgbd_frame npz, the input of 'hug predict --rgbd'."""
    from aria2mano.pipeline.frames import export_frame

    click.echo(f"frame -> {export_frame(work, output, camera, index)}")


@main.command("export")
@click.argument("works", nargs=-1, required=True, type=click.Path(exists=True, path_type=Path))
@click.option("-o", "--output", type=click.Path(path_type=Path), required=True, help="Dataset folder.")
@click.option(
    "--subsets", default="", help="Nested video-level subsets, e.g. 25k,50k,100k (all is always added)."
)
@click.option(
    "--shard", default=None, metavar="i/n", help="Export only recordings with index % n == i (job i)."
)
@click.option(
    "--workers", type=click.IntRange(1), default=1, show_default=True, help="Recordings read in parallel."
)
@click.option(
    "--shard-size", type=click.IntRange(1), default=1000, show_default=True, help="Entries per tar shard."
)
@click.option(
    "--merge", "merge_only", is_flag=True, help="Only merge the jobs' indexes into index.csv/dataset.json."
)
@click.option("--include-pending", is_flag=True, help="Also export recordings not reviewed yet.")
@click.option("--no-gray", is_flag=True, help="RGB entries only.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the ranking.")
@click.option("--name", default="hugs", show_default=True)
@_mano_dir
@click.option("--beta", default=None, help="The canonical hand's shape (must match process).")
@reports_input_errors
def export(
    works: tuple[Path, ...],
    output: Path,
    workers: int,
    shard_size: int,
    subsets: str,
    shard: str | None,
    merge_only: bool,
    include_pending: bool,
    no_gray: bool,
    seed: int,
    name: str,
    mano_dir: Path | None,
    beta: str | None,
) -> None:
    """Processed recordings (WORK/<id> folders, or WORK folders holding them) -> a sharded
    WebDataset-layout dataset with index.csv, dataset.json and hand.npz."""
    from aria2mano.hand.canonical import make_canonical_hand
    from aria2mano.hand.model_file import load_mano
    from aria2mano.pipeline.export import ExportParams, export_job, merge, parse_subsets

    betas = parse_beta(beta)
    hand = make_canonical_hand(load_mano("right", mano_dir), np.zeros(10) if betas is None else betas)
    params = ExportParams(
        include_pending=include_pending, include_gray=not no_gray, seed=seed, shard_entries=shard_size
    )
    sizes = parse_subsets(subsets)
    index, count = _shard(shard)
    if not merge_only:
        found = sorted(
            {p for w in works for p in ([w] if (w / "source.json").exists() else w.glob("*/source.json"))}
        )
        folders = sorted(p if p.is_dir() else p.parent for p in found)
        if not folders:
            raise CliError(f"{works[0]}: no processed recordings (WORK/<id>/source.json) found")
        mine = [w for k, w in enumerate(folders) if k % count == index]
        summary = export_job(mine, output, hand, params, job=index, workers=workers)
        if summary.get("resumed"):
            click.echo(f"job {index}: unchanged since the last export, kept")
        for rec, why in summary["skipped"].items():
            click.echo(f"skipped  {rec}: {why}")
        click.echo(f"job {index}: {summary['entries']} entries")
    if merge_only or count == 1:
        doc = merge(output, hand, params, sizes, name)
        counts = doc["counts"]
        click.echo(f"dataset {output}: {counts['entries']} entries from {counts['recordings']} recordings")


@main.command("grasps")
@click.argument("works", nargs=-1, required=True, type=click.Path(exists=True, path_type=Path))
@click.option("-o", "--output", type=click.Path(path_type=Path), required=True, help="A .grasps.npz file.")
@click.option("--include-pending", is_flag=True, help="Also recordings not reviewed yet.")
@_mano_dir
@click.option("--beta", default=None, help="The canonical hand's shape (must match process).")
@reports_input_errors
def grasps(
    works: tuple[Path, ...], output: Path, include_pending: bool, mano_dir: Path | None, beta: str | None
) -> None:
    """The grasp recovered from each approved recording -> one hug.grasps file (world frame).

    One row per recording, object_id from its prompts. Replayed with 'aria2mesh bench eval'
    on a benchmark whose scenes the recordings show (in the benchmark's world frame, as in the
    synthetic world), it is the paper's human-grasp oracle.
    """
    from aria2mano.hand.canonical import make_canonical_hand
    from aria2mano.hand.model_file import load_mano
    from aria2mano.pipeline.recovered import write_recovered_grasps

    betas = parse_beta(beta)
    hand = make_canonical_hand(load_mano("right", mano_dir), np.zeros(10) if betas is None else betas)
    found = sorted(
        {
            p.parent
            for w in works
            for p in ([w / "source.json"] if (w / "source.json").exists() else w.glob("*/source.json"))
        }
    )
    if not found:
        raise CliError(f"{works[0]}: no processed recordings (WORK/<id>/source.json) found")
    count, skipped = write_recovered_grasps(found, hand, output, include_pending)
    for rec, why in skipped.items():
        click.echo(f"skipped  {rec}: {why}")
    click.echo(f"wrote {count} grasps to {output}")


@main.group()
def hand() -> None:
    """The MANO hand model (official pickle via --mano-dir/$MANO_DIR, or the open surrogate)."""


_side = click.option("--side", type=click.Choice(["right", "left"]), default="right", show_default=True)
_beta = click.option(
    "--beta",
    default=None,
    metavar="B0,...,B9",
    help="The 10 shape coefficients (default: zeros; the paper's subject beta is not published).",
)


@hand.command("export")
@_mano_dir
@_side
@_beta
@click.option("-o", "--output", type=click.Path(path_type=Path), required=True, help="hand.npz to write.")
@reports_input_errors
def hand_export(mano_dir: Path | None, side: str, beta: str | None, output: Path) -> None:
    """Write the canonical-hand file (format hug.canonical_hand) for one fixed shape."""
    from aria2mano.hand.canonical import make_canonical_hand, save_canonical_hand
    from aria2mano.hand.model_file import load_mano

    model = load_mano(side, mano_dir)  # type: ignore[arg-type]
    betas = parse_beta(beta)
    canonical = make_canonical_hand(model, np.zeros(10) if betas is None else betas)
    save_canonical_hand(canonical, output)
    click.echo(f"wrote {output} ({model.source} {side} hand, checksum {canonical.checksum[:12]})")


@hand.command("show")
@_mano_dir
@_side
@_beta
@click.option(
    "--pose",
    "poses",
    multiple=True,
    type=click.Choice(["flat", "fist", "pinch"]),
    help="Named pose; repeat for several panels (default: flat, fist and pinch).",
)
@click.option(
    "--pose-file",
    type=click.Path(path_type=Path),
    default=None,
    help=".npy with 15x3 finger axis-angles or 15x3x3 rotations (MANO joints 1..15).",
)
@click.option("-o", "--output", type=click.Path(path_type=Path), required=True, help="PNG to write.")
@reports_input_errors
def hand_show(
    mano_dir: Path | None,
    side: str,
    beta: str | None,
    poses: tuple[str, ...],
    pose_file: Path | None,
    output: Path,
) -> None:
    """Draw the posed hand mesh with its skeleton and 21 landmarks to a PNG."""
    from aria2mano.hand.show import render_poses

    betas = parse_beta(beta)
    named = list(poses) if poses or pose_file else ["flat", "fist", "pinch"]
    render_poses(load_side=side, mano_dir=mano_dir, betas=betas, names=named, pose_file=pose_file,
                 output=output)  # fmt: skip
    click.echo(f"wrote {output}")
