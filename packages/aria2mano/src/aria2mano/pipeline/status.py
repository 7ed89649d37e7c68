"""Stage status records (``hug.stage_status`` v1, docs/formats.md §5) and the rerun rule.

A stage is skipped when its ``status.json`` says done or rejected with an unchanged
fingerprint (a hash of the stage name, its parameters and the upstream fingerprints); any other
stage runs again, and so do the ones after it.
"""

from __future__ import annotations

import hashlib
import json
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from aria2mano import __version__
from aria2mano.errors import InputError
from aria2mano.io.atomic import remove_temporaries, write_json

STAGES = ("depth", "prompts", "masks", "grasp_frame", "mano_fit", "review")
FORMAT, VERSION = "hug.stage_status", 1


class Rejected(Exception):
    """A stage ran correctly but a filter excludes the recording; ``reason`` is a code."""

    def __init__(self, reason: str, detail: str = "") -> None:
        super().__init__(detail or reason)
        self.reason = reason


@dataclass
class StageResult:
    outputs: list[Path] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    measurements: dict = field(default_factory=dict)  # what the stage measured about its input


def fingerprint(stage: str, params: dict, upstream: list[str]) -> str:
    text = json.dumps({"stage": stage, "params": params, "upstream": upstream}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def read_status(folder: Path) -> dict | None:
    path = folder / "status.json"
    if not path.exists():
        return None
    try:
        doc = json.loads(path.read_text())
    except json.JSONDecodeError:
        return None
    return doc if doc.get("format") == FORMAT and doc.get("version") == VERSION else None


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def run_stage(
    recording: str,
    stage: str,
    folder: Path,
    params: dict,
    upstream: list[str],
    *,
    force: bool,
    fn: Callable[[Path], StageResult],
    seed: int | None = None,
) -> dict:
    """Run ``fn(folder)`` unless finished with the same fingerprint; always leaves a status."""
    fp = fingerprint(stage, params, upstream)
    previous = read_status(folder)
    if not force and previous and previous["fingerprint"] == fp and previous["state"] in ("done", "rejected"):
        return previous
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "status.json").unlink(missing_ok=True)
    for sub in [folder, *(p for p in folder.rglob("*") if p.is_dir() and ".tmp-" not in p.name)]:
        remove_temporaries(sub)  # what an interrupted run (Ctrl-C, kill) of this stage left behind
    started = time.time()
    doc = {
        "format": FORMAT,
        "version": VERSION,
        "part": "status",
        "recording": recording,
        "stage": stage,
        "params": params,
        "fingerprint": fp,
        "reason": None,
        "error": None,
        "outputs": {},
        "warnings": [],
        "measurements": {},
        "seed": seed,
        "created_by": f"aria2mano {__version__}",
    }
    try:
        result = fn(folder)
        doc["state"] = "done"
        doc["outputs"] = {str(p.relative_to(folder)): _sha256(p) for p in result.outputs}
        doc["warnings"] = result.warnings
        doc["measurements"] = result.measurements
    except Rejected as exc:
        doc.update(state="rejected", reason=exc.reason, error=str(exc))
    except InputError as exc:
        doc.update(state="failed", error=str(exc))
    except Exception as exc:  # one bad recording must not stop the others: record why, move on
        last = traceback.extract_tb(exc.__traceback__)[-1]
        doc.update(
            state="failed", error=f"{type(exc).__name__}: {exc} ({Path(last.filename).name}:{last.lineno})"
        )
    finished = time.time()
    doc.update(started_at=_iso(started), finished_at=_iso(finished), duration_s=round(finished - started, 3))
    write_json(folder / "status.json", doc, sort_keys=True)
    return doc


def _iso(t: float) -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(t))
