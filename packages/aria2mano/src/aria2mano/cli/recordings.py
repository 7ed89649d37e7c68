"""``aria2mano validate``, ``extract`` and ``frame``: recordings in and frames out."""

from __future__ import annotations

from pathlib import Path

import click

from aria2mano.cli_errors import CliError, OutputPath, reports_input_errors
from aria2mano.errors import InputError


@click.command("validate")
@click.argument("recordings", nargs=-1, required=True, type=click.Path(path_type=Path))
@reports_input_errors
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


@click.command("extract")
@click.argument("vrs", type=click.Path(path_type=Path))
@click.option(
    "--mps",
    type=click.Path(exists=True, file_okay=False, path_type=Path),
    default=None,
    help="MPS output folder (slam/, hand_tracking/); without it the on-device VIO and hand "
    "tracking streams are used.",
)
@click.option("-o", "--output", type=OutputPath(folder=True), required=True, help="Recording folder.")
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

    extract(vrs, output, mps=mps, location=location, rec_id=rec_id)
    rec = read_recording(output)
    frames = ", ".join(f"{s.label} {len(s.files)}" for s in rec.cameras.values())
    click.echo(f"wrote {output}: {rec.id} ({frames})")


@click.command("frame")
@click.argument("work", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--camera", default="camera-rgb", show_default=True, help="camera-rgb or a gray camera label.")
@click.option(
    "--index", type=click.IntRange(0), default=None, help="Frame index [default: the prompted frame]."
)
@click.option("-o", "--output", type=OutputPath(folder=False), required=True, help="Output .npz file.")
@reports_input_errors
def frame(work: Path, camera: str, index: int | None, output: Path) -> None:
    """Write one processed frame (undistorted image, stereo depth, K, pose, prompt clicks) as a
    hug.rgbd_frame npz, the input of 'hug predict --rgbd'."""
    from aria2mano.pipeline.frames import export_frame

    click.echo(f"frame -> {export_frame(work, output, camera, index)}")
