"""Stage ``mano_fit``: MANO fitted to the right hand in every grasp-frame candidate, batched.

Writes ``fit.grasps.npz`` (world frame, posed with the canonical hand's fixed β): one row per
candidate (``view_id`` = its timestamp) and a last row ``view_id = "grasp"``, the grasp the
dataset uses. That row is fitted to the landmarks averaged over the candidates within
``hold_window_s`` of the grasp frame: they passed the stillness test, so the hand is the same
in all of them and averaging divides the tracking noise (3 mm per landmark on the synthetic
world) by the square root of their number. ``fit.json`` has the per-frame fingertip error and
anatomy loss.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from aria2mano.fitting.mano_fit import ManoFitter
from aria2mano.hand.canonical import CanonicalHand
from aria2mano.io.atomic import write_json
from aria2mano.io.grasps import write_grasps
from aria2mano.io.recording import Recording
from aria2mano.pipeline.hands import hands_at
from aria2mano.pipeline.status import StageResult


def run_fit(
    rec: Recording,
    folder: Path,
    grasp_frame: dict,
    fitter: ManoFitter,
    hand: CanonicalHand,
    *,
    hold_window_s: float = 0.5,
) -> StageResult:
    cands = grasp_frame["candidates"]
    t = np.array([c["timestamp_ns"] for c in cands], np.int64)
    n = len(t)
    hands = hands_at(t, rec.hand_tracking(), rec.trajectory())
    right, valid = hands.landmarks[:, 1], hands.valid(1)
    near = np.abs(t - grasp_frame["timestamp_ns"]) <= hold_window_s * 1e9
    held = np.nanmean(np.where(valid[near, :, None], right[near], np.nan), axis=0)
    rows = np.concatenate([right, held[None]])
    rows_valid = np.concatenate([valid, np.isfinite(held).all(-1)[None]])
    fit = fitter.fit(rows, valid=rows_valid, final_betas=hand.arrays["betas"])
    grasps = write_grasps(
        folder / "fit.grasps.npz",
        fit.wrist_position,
        fit.global_rotation,
        fit.finger_rotations,
        fit.landmarks,
        frame="world",
        hand_checksum=hand.checksum,
        side=hand.header["side"],
        view_id=[*(str(x) for x in t), "grasp"],
        score=-fit.quality,
        recording=rec.id,
    )
    per_frame = [
        {
            "timestamp_ns": int(x),
            "fingertip_error_m": float(e),
            "anatomy_loss": float(a),
            "quality": float(q),
            "iterations": fit.iterations,
            "start": "cold",
        }
        for x, e, a, q in zip(
            t, fit.fingertip_error_m[:n], fit.anatomy_loss[:n], fit.quality[:n], strict=True
        )
    ]
    doc = {
        "format": "hug.stage_status",
        "version": 1,
        "part": "mano_fit",
        "grasp_timestamp_ns": grasp_frame["timestamp_ns"],
        "hand_checksum": hand.checksum,
        "betas_fitted": fit.betas.tolist(),
        "per_frame": per_frame,
        "grasp": {
            "frames_averaged": int(near.sum()),
            "fingertip_error_m": float(fit.fingertip_error_m[n]),
            "anatomy_loss": float(fit.anatomy_loss[n]),
        },
    }
    return StageResult([grasps, write_json(folder / "fit.json", doc, sort_keys=True)])


def load_fit(folder: Path) -> tuple[dict, dict[str, np.ndarray]]:
    doc = json.loads((folder / "fit.json").read_text())
    with np.load(folder / "fit.grasps.npz", allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files if k != "header"}
    return doc, arrays
