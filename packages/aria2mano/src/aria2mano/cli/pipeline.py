"""``aria2mano process``, ``review``, ``approve``, ``export`` and ``grasps``: the pipeline."""

from __future__ import annotations

from pathlib import Path

import click

from aria2mano.cli.options import canonical_hand, hand_betas, hand_options, parse_shard
from aria2mano.cli_errors import CliError, OutputPath, reports_input_errors


@click.command("process")
@click.argument("recordings", nargs=-1, required=True, type=click.Path(path_type=Path))
@click.option(
    "--work",
    type=OutputPath(folder=True),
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
@click.option(
    "--threads",
    type=click.IntRange(0),
    default=0,
    show_default=True,
    help="Threads over each recording's frames in the depth and masks stages (0: the machine's cores "
    "shared among the --workers). The outputs are the same for any number.",
)
@click.option("--shard", default=None, metavar="i/n", help="Process only recordings with index % n == i.")
@click.option(
    "--force",
    type=click.Choice(["depth", "prompts", "masks", "grasp_frame", "mano_fit"]),
    default=None,
    help="Rerun from this stage on, even if finished.",
)
@hand_options
@reports_input_errors
def process(
    *,
    recordings: tuple[Path, ...],
    work: Path,
    prompts: Path | None,
    locator_url: str | None,
    workers: int,
    threads: int,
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

    cfg = ProcessConfig(
        work=work,
        prompts=prompts,
        locator_url=locator_url,
        mano_dir=None if mano_dir is None else str(mano_dir),
        betas=hand_betas(beta),
        force=force,
        frame_threads=threads,
    )
    results = process_all(list(recordings), cfg, workers=workers, shard=parse_shard(shard))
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


@click.command("review")
@click.argument("work", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--host", default="127.0.0.1", show_default=True, help="Address to bind (keep it local).")
@click.option(
    "--port",
    type=click.IntRange(0, 65535),
    default=8765,
    show_default=True,
    help="Port to serve on (0: any free one; the address served is printed).",
)
@click.option(
    "--prompts",
    type=click.Path(exists=True, path_type=Path),
    default=None,
    help="The prompts process used (stages rerun with them unless the review changed them).",
)
@hand_options
@reports_input_errors
def review(
    *, work: Path, host: str, port: int, prompts: Path | None, mano_dir: Path | None, beta: str | None
) -> None:
    """Serve a local page to step through processed recordings (WORK/<id>), add or remove
    object points and re-propagate the mask, pick the grasp frame, and approve or mark "no
    stable grasp". Only WORK's data is served; stop with Ctrl-C."""
    from aria2mano.pipeline.process import ProcessConfig
    from aria2mano.review.server import ReviewApp, make_server

    cfg = ProcessConfig(
        work=work,
        prompts=prompts,
        mano_dir=None if mano_dir is None else str(mano_dir),
        betas=hand_betas(beta),
    )
    app = ReviewApp(work, cfg)
    if not app.ids():
        raise CliError(
            f"{work}: holds no processed recording (no <id>/source.json); run aria2mano process first"
        )
    server = make_server(app, host, port)
    if host not in ("127.0.0.1", "localhost", "::1"):
        click.echo(f"warning: serving {work} on {host}, reachable from other machines", err=True)
    click.echo(f"review {work} at http://{host}:{server.server_address[1]}/  (Ctrl-C stops)")
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()


@click.command("approve")
@click.argument("works", nargs=-1, required=True, type=click.Path(exists=True, path_type=Path))
@click.option(
    "--decision",
    type=click.Choice(["accept", "reject", "pending"]),
    default="accept",
    show_default=True,
    help="accept: kept by export and grasps; reject: left out; pending: not reviewed yet (kept only "
    "with --include-pending).",
)
@click.option("--reviewer", default=None, help="Who reviewed, recorded in WORK/<id>/review/review.json.")
@click.option("--notes", default="", help="Free-text notes recorded with the decision in review.json.")
@reports_input_errors
def approve(works: tuple[Path, ...], decision: str, reviewer: str | None, notes: str) -> None:
    """Record the review decision of processed recordings (WORK/<recording_id> folders);
    export takes only accepted ones."""
    from aria2mano.pipeline.process import set_review

    for w in works:
        set_review(w, decision, reviewer, notes)
        click.echo(f"{decision:<8} {w}")


@click.command("export")
@click.argument("works", nargs=-1, required=True, type=click.Path(exists=True, path_type=Path))
@click.option("-o", "--output", type=OutputPath(folder=True), required=True, help="Dataset folder.")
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
@click.option("--seed", type=click.IntRange(0), default=0, show_default=True, help="Seed of the ranking.")
@click.option("--name", default="hugs", show_default=True, help="The dataset's name in dataset.json.")
@hand_options
@reports_input_errors
def export(
    *,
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
    from aria2mano.pipeline.export import ExportParams, export_job, merge, parse_subsets
    from aria2mano.pipeline.work import find_work_folders, in_shard

    hand = canonical_hand(mano_dir, beta)
    params = ExportParams(
        include_pending=include_pending, include_gray=not no_gray, seed=seed, shard_entries=shard_size
    )
    sizes = parse_subsets(subsets)
    index, count = parse_shard(shard)
    if not merge_only:
        mine = in_shard(find_work_folders(works), (index, count))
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


@click.command("grasps")
@click.argument("works", nargs=-1, required=True, type=click.Path(exists=True, path_type=Path))
@click.option("-o", "--output", type=OutputPath(folder=False), required=True, help="A .grasps.npz file.")
@click.option("--include-pending", is_flag=True, help="Also recordings not reviewed yet.")
@hand_options
@reports_input_errors
def grasps(
    works: tuple[Path, ...], output: Path, include_pending: bool, mano_dir: Path | None, beta: str | None
) -> None:
    """The grasp recovered from each approved recording -> one hug.grasps file (world frame).

    One row per recording, object_id from its prompts. Replayed with 'aria2mesh bench eval'
    on a benchmark whose scenes the recordings show (in the benchmark's world frame, as in the
    synthetic world), it is the paper's human-grasp oracle.
    """
    from aria2mano.pipeline.recovered import write_recovered_grasps
    from aria2mano.pipeline.work import find_work_folders

    hand = canonical_hand(mano_dir, beta)
    count, skipped = write_recovered_grasps(find_work_folders(works), hand, output, include_pending)
    for rec, why in skipped.items():
        click.echo(f"skipped  {rec}: {why}")
    click.echo(f"wrote {count} grasps to {output}")
