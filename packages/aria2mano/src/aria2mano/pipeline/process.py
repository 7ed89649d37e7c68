"""``aria2mano process``: run the stages of each recording in order, resumably.

Every stage writes its result and a ``status.json`` under ``WORK/<recording_id>/<stage>/``
(docs/formats.md §5). A stage is skipped when it finished with the same fingerprint; a failed or
rejected stage stops that recording (the reason is in its status) and the others go on.
Recordings run in a process pool, and each one's frames on threads in the depth and masks
stages (``pipeline/threads.py``); ``shard=(i, n)`` keeps recordings whose position in the sorted
input is i modulo n, so a scheduler's job array splits the work without a coordinator.
"""

from __future__ import annotations

import json
import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import torch

from aria2mano.errors import InputError
from aria2mano.fitting.mano_fit import FitParams, ManoFitter
from aria2mano.hand.canonical import make_canonical_hand
from aria2mano.hand.layer import ManoLayer
from aria2mano.hand.model_file import load_mano
from aria2mano.io.atomic import write_json
from aria2mano.io.recording import read_recording
from aria2mano.pipeline.depth import DepthParams, run_depth
from aria2mano.pipeline.fit import run_fit
from aria2mano.pipeline.grasp_frame import GraspFrameParams, load_grasp_frame, run_grasp_frame
from aria2mano.pipeline.masks import MaskParams, run_masks
from aria2mano.pipeline.prompts import HttpLocator, load_stage_prompts, run_prompts
from aria2mano.pipeline.status import STAGES, StageResult, run_stage
from aria2mano.pipeline.work import in_shard

# What each stage reads of the recording (Recording.input_digests); its fingerprint covers them.
INPUTS = {
    "depth": ("stereo", "trajectory"),  # the trajectory: the metric stereo check
    "prompts": ("rgb",),
    "masks": ("rgb", "trajectory"),
    "grasp_frame": ("rgb", "trajectory", "hand_tracking"),
    "mano_fit": ("rgb", "trajectory", "hand_tracking"),
    "review": (),
}


@dataclass(frozen=True)
class ProcessConfig:
    work: Path
    prompts: Path | None = None  # a prompts file, or a folder of <recording_id>.json
    locator_url: str | None = None  # a pointing service asked when a recording has no prompts
    mano_dir: str | None = None
    betas: tuple[float, ...] = (0.0,) * 10
    force: str | None = None  # rerun from this stage on
    frame_threads: int = 0  # threads over a recording's frames (depth, masks); 0: cores / workers
    depth: DepthParams = field(default_factory=DepthParams)
    masks: MaskParams = field(default_factory=MaskParams)
    grasp_frame: GraspFrameParams = field(default_factory=GraspFrameParams)
    fit: FitParams = field(default_factory=FitParams)


def _prompts_file(cfg: ProcessConfig, rec_id: str, work: Path) -> Path | None:
    review = work / "review" / "review_prompts.json"  # points added in the review app win
    if review.exists():
        return review
    if cfg.prompts is None:
        return None
    path = cfg.prompts / f"{rec_id}.json" if cfg.prompts.is_dir() else cfg.prompts
    return path if path.exists() else None


def process_recording(path: Path, cfg: ProcessConfig) -> dict:
    """Run every stage of one recording; returns {stage: state} and the stopping reason."""
    torch.set_num_threads(1)  # recordings run in parallel processes
    try:
        rec = read_recording(path)
    except InputError as exc:
        return {"recording": str(path), "state": "failed", "error": str(exc), "stages": {}}
    work = cfg.work / rec.id
    source = str(Path(path).resolve())
    if (work / "source.json").exists():  # the id is taken by another recording?
        other = json.loads((work / "source.json").read_text()).get("recording")
        if other != source:
            error = (
                f"{path}: id {rec.id!r} is already used in {work} by {other}; give one of them "
                "another id (recording.json 'id', or the id given to aria2mano extract)"
            )
            return {"recording": str(path), "state": "failed", "error": error, "stages": {}}
    write_json(work / "source.json", {"recording": source, "id": rec.id}, sort_keys=True)
    model = load_mano("right", cfg.mano_dir)
    hand = make_canonical_hand(model, list(cfg.betas))
    fitter = ManoFitter(ManoLayer(model, dtype=torch.float64, validate=False), cfg.fit)
    prompts_file = _prompts_file(cfg, rec.id, work)
    locator = HttpLocator(cfg.locator_url) if cfg.locator_url else None
    choice = work / "review" / "grasp_frame_choice.json"  # a frame picked in the review app
    chosen_ns = int(json.loads(choice.read_text())["timestamp_ns"]) if choice.exists() else None
    threads = cfg.frame_threads or os.cpu_count() or 1
    stages = {
        "depth": (asdict(cfg.depth), lambda d: run_depth(rec, d, cfg.depth, threads=threads)),
        "prompts": (
            {
                "locator": cfg.locator_url,
                "file": None if prompts_file is None else str(prompts_file),
                "content": None if prompts_file is None else prompts_file.read_text(),
            },
            lambda d: run_prompts(rec, d, prompts_file, locator),
        ),
        "masks": (
            asdict(cfg.masks),
            lambda d: run_masks(
                rec, d, work / "depth", load_stage_prompts(work / "prompts"), cfg.masks, threads=threads
            ),
        ),
        "grasp_frame": (
            {**asdict(cfg.grasp_frame), **asdict(cfg.fit), "chosen_ns": chosen_ns},
            lambda d: run_grasp_frame(rec, d, work / "masks", fitter, cfg.grasp_frame, chosen_ns=chosen_ns),
        ),
        "mano_fit": (
            {**asdict(cfg.fit), "hand": hand.checksum},
            lambda d: run_fit(rec, d, load_grasp_frame(work / "grasp_frame"), fitter, hand),
        ),
        "review": ({}, lambda d: _pending_review(rec.id, d)),
    }
    states: dict[str, str] = {}
    upstream: list[str] = [rec.id]
    forcing = False
    for name in STAGES:
        params, fn = stages[name]
        forcing = forcing or cfg.force == name
        if name == "review" and (work / "review" / "review.json").exists() and not forcing:
            states[name] = "done"
            continue
        inputs = {key: rec.input_digests[key] for key in INPUTS[name]}
        status = run_stage(
            rec.id,
            name,
            work / name,
            {**params, "inputs": inputs},
            upstream,
            force=forcing,
            fn=fn,
            seed=rec.seed,
        )
        states[name] = status["state"]
        upstream = [*upstream, status["fingerprint"]]
        if status["state"] != "done":
            return {
                "recording": rec.id,
                "state": status["state"],
                "stage": name,
                "reason": status.get("reason"),
                "error": status.get("error"),
                "stages": states,
            }
    return {"recording": rec.id, "state": "done", "stages": states}


def _pending_review(rec_id: str, folder: Path) -> StageResult:
    doc = {
        "format": "hug.stage_status",
        "version": 1,
        "part": "review",
        "decision": "pending",
        "reviewer": None,
        "notes": "",
        "edited": [],
    }
    return StageResult([write_json(folder / "review.json", doc, sort_keys=True)])


def set_review(work: Path, decision: str | None, reviewer: str | None = None, notes: str | None = "") -> Path:
    """Record a review decision for one processed recording (what the review app's buttons do);
    a ``decision`` other than accept, reject or pending (None included) is an ``InputError``."""
    if decision not in ("accept", "reject", "pending"):
        raise InputError(f"decision: expected accept, reject or pending, got {decision!r}")
    if not (work / "mano_fit" / "status.json").exists():
        raise InputError(f"{work}: not a processed recording (no mano_fit stage)")
    path = work / "review" / "review.json"
    old = json.loads(path.read_text()) if path.exists() else {}
    doc = {
        "format": "hug.stage_status",
        "version": 1,
        "part": "review",
        "decision": decision,
        "reviewer": reviewer,
        "notes": notes,
        "edited": old.get("edited", []),
    }
    return write_json(path, doc, sort_keys=True)


def _declared_id(path: Path) -> str | None:
    """The id in a recording's recording.json, or None when it cannot be read (reported later)."""
    try:
        return str(json.loads((Path(path) / "recording.json").read_text())["id"])
    except (OSError, ValueError, KeyError, TypeError):
        return None


def process_all(
    paths: list[Path],
    cfg: ProcessConfig,
    workers: int = 1,
    shard: tuple[int, int] = (0, 1),
    progress: bool = True,
) -> list[dict]:
    from tqdm import tqdm

    chosen = in_shard(paths, shard)
    if not cfg.frame_threads:  # the cores shared among the recordings run at once
        cfg = replace(cfg, frame_threads=max(1, (os.cpu_count() or 1) // max(1, min(workers, len(chosen)))))
    results = []
    seen: dict[str, Path] = {}  # two recordings of one batch with the same id: the later ones fail
    for p in list(chosen):
        rec_id = _declared_id(p)
        if rec_id is not None and rec_id in seen:
            chosen.remove(p)
            results.append(
                {
                    "recording": str(p),
                    "state": "failed",
                    "stages": {},
                    "error": f"{p}: id {rec_id!r} is also the id of {seen[rec_id]} in this batch",
                }
            )
        elif rec_id is not None:
            seen[rec_id] = p
    bar = tqdm(total=len(chosen), desc="recordings", unit="rec", disable=not progress)
    if workers > 1 and len(chosen) > 1:
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
            for r in pool.map(process_recording, chosen, [cfg] * len(chosen)):
                results.append(r)
                bar.update()
    else:
        for p in chosen:
            results.append(process_recording(p, cfg))
            bar.update()
    bar.close()
    return results
