"""``hug predict --verify``: one frame's samples simulated on the object as the frame sees it.

What ``hug bench --verify`` does per view (``evaluation/bench.py``), for one prediction: the
clicked object's observed points completed into a convex hull on its support
(``perception/observed_object.py``), every sample run by ``aria2mesh bench eval`` with the MANO
simulation hand baked from the predictor's canonical hand (``aria2mesh hand bake``) and
aria2mesh's default protocol, then the samples that lift the estimate first, the shallowest in
it first, the rest in their order (``evaluation/bench.lifters_first``). The estimate's mass and
friction are ``io/observed_bench.ObservedContact``'s: one frame cannot tell them.

Files, all under ``work``: ``hand.npz`` and ``sim_hand/`` (the baked hand), ``bench/`` (the
estimate as a benchmark), ``samples.grasps.npz`` and ``results/`` (aria2mesh's).
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, cast

import numpy as np

from hug_grasp.evaluation.aria2mesh import run_aria2mesh
from hug_grasp.evaluation.bench import lifters_first, observed_entry, simulate_on_estimates
from hug_grasp.prediction.frame import Prediction

if TYPE_CHECKING:
    from hug_grasp.evaluation.bench import EstimateOutcome

# What the estimate stands for in the observed benchmark (bench.json needs a split, category
# and size for every object; the evaluation reads split "all").
ESTIMATE_SOURCE = {"split": "test", "category": "observed", "size": "observed"}


@dataclass(frozen=True)
class FrameVerification:
    """A prediction's samples run on its estimate, each array in the prediction's order."""

    order: np.ndarray  # (K,) int: lifters first, shallowest first, then the rest in order
    lifts: np.ndarray  # (K,) bool: the sample lifted the estimate by the protocol
    depth_m: np.ndarray  # (K,) how deep the grasp pose starts inside the estimate (0: not in it)
    estimate_volume_m3: float

    def apply(self, prediction: Prediction) -> Prediction:
        """``prediction`` with its grasps (and scores) in :attr:`order`."""
        scores = None if prediction.scores is None else [prediction.scores[i] for i in self.order]
        return replace(prediction, grasps=prediction.grasps.select(self.order), scores=scores)


def verify_prediction(
    prediction: Prediction, hand_file: Path, work: Path, *, workers: int = 1
) -> FrameVerification | None:
    """Simulate every sample of ``prediction`` on the clicked object as its frame sees it
    (module docstring), with the hand of ``hand_file`` (the predictor's canonical hand.npz).
    None when the frame shows too little of the object to complete it (no support under it,
    or too few points off it). Needs the ``aria2mesh`` command (an ``InputError`` naming the
    extra otherwise)."""
    name = "clicked" if prediction.grasps.object_id is None else str(prediction.grasps.object_id[0])
    entry = observed_entry(prediction, "", {"name": name, **ESTIMATE_SOURCE})
    if entry is None:
        return None
    work.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(hand_file, work / "hand.npz")
    run_aria2mesh("hand", "bake", str(work / "hand.npz"), "-o", str(work / "sim_hand"))
    doc = {"hand": "hand.npz", "hand_checksum": prediction.grasps.hand_checksum, "protocol": {}}
    grasps = prediction.grasps.to_world()
    # Its one entry is not None: simulated, so its outcome is not None either.
    (outcome,) = cast(
        "list[EstimateOutcome]", simulate_on_estimates(work, doc, [grasps], [entry], work, workers=workers)
    )
    order = lifters_first(outcome.lifts, outcome.depth_m)
    return FrameVerification(order, outcome.lifts, outcome.depth_m, float(entry.volume_m3))
