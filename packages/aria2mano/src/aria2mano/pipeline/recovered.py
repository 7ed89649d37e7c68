"""The grasp recovered from each processed recording, as one ``hug.grasps`` file.

One row per recording that passed every stage and was approved: the ``"grasp"`` row of its
``mano_fit`` stage (world frame of the recording's trajectory), with ``object_id`` from its
prompts and ``view_id`` the recording id. When the recordings show a benchmark's objects in the
benchmark's world frame (as the synthetic world's do), ``aria2mesh bench eval`` replays the file:
the paper's human-grasp oracle, which tells how much the pipeline's error costs.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from aria2mano.errors import InputError
from aria2mano.hand.canonical import CanonicalHand
from aria2mano.io.grasps import write_grasps
from aria2mano.pipeline.fit import load_fit
from aria2mano.pipeline.status import STAGES, read_status


def not_exportable(work: Path, include_pending: bool = False) -> str:
    """Why a processed recording is not exported ("" when it is): a stage not done, or its review
    decision."""
    for stage in STAGES[:-1]:
        status = read_status(work / stage)
        if status is None or status["state"] != "done":
            detail = (
                "not run"
                if status is None
                else f"{status['state']} ({status.get('reason') or status.get('error')})"
            )
            return f"stage {stage}: {detail}"
    review = work / "review" / "review.json"
    decision = json.loads(review.read_text())["decision"] if review.exists() else "pending"
    if decision != "accept" and not (decision == "pending" and include_pending):
        return f"review decision {decision!r}"
    return ""


def write_recovered_grasps(
    works: list[Path], hand: CanonicalHand, out: Path, include_pending: bool = False
) -> tuple[int, dict[str, str]]:
    """Write the recovered grasps of ``works`` (WORK/<id> folders) to ``out``; returns the row
    count and, per skipped recording, why."""
    rows: dict[str, list] = {
        k: [] for k in ("wrist_position", "wrist_rotation", "finger_rotations", "landmarks")
    }
    objects, recordings, skipped = [], [], {}
    for work in works:
        why = not_exportable(work, include_pending)
        if why:
            skipped[work.name] = why
            continue
        doc, fit = load_fit(work / "mano_fit")
        if doc["hand_checksum"] != hand.checksum:
            raise InputError(
                f"{work}: fitted with hand {doc['hand_checksum'][:12]}, writing {hand.checksum[:12]}"
            )
        row = list(fit["view_id"]).index("grasp")
        for key, values in rows.items():
            values.append(fit[key][row])
        prompts = json.loads((work / "prompts" / "prompts.json").read_text())
        objects.append(str(prompts.get("object_id") or ""))
        recordings.append(work.name)
    if not recordings:
        raise InputError(
            f"no exportable recording among {len(works)} ({'; '.join(sorted(set(skipped.values())))})"
        )
    write_grasps(
        out,
        *(np.stack(v) for v in rows.values()),
        frame="world",
        hand_checksum=hand.checksum,
        side=hand.header["side"],
        view_id=recordings,
        object_id=objects,
        source="aria2mano recovered grasps",
    )
    return len(recordings), skipped
