"""The Python API: what ``hug predict`` does, as calls.

    import hug_grasp

    model = hug_grasp.load_model()              # --checkpoint, $HUG_CHECKPOINT or the shipped model
    pred = model.predict(rgb, depth, K, click=(112, 98), k=16)
    pred.grasps.wrist_position                  # (16, 3) metres, camera frame, best first
    pred.to_mano_params()                       # smplx's global_orient, hand_pose, transl, betas
    pred.save("out/")                           # hug predict's files: grasps, prediction.json, pictures

``load_model(method="heuristic", hand="hand.npz")`` is the geometric baseline on the same
inputs. ``predict(..., verify=True)`` simulates every sample on the clicked object as the frame
sees it and puts those that lift it first (needs aria2mesh, as ``hug predict --verify``). Bad
input raises ``hug_grasp.errors.InputError`` naming the argument or the file.
"""

from __future__ import annotations

import os
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import cast

import numpy as np

from hug_grasp.errors import InputError
from hug_grasp.io.canonical_hand import CanonicalHand, load_canonical_hand
from hug_grasp.io.grasps import Grasps
from hug_grasp.io.mano_params import ManoParams, mano_params
from hug_grasp.io.rgbd_frame import RgbdFrame, rgbd_frame
from hug_grasp.prediction.frame import GraspPredictor, Prediction, predict_frame
from hug_grasp.prediction.loading import checkpoint_origin, checkpoint_summary, load_predictor

METHODS = ("model", "heuristic")


@dataclass(frozen=True)
class GraspPrediction:
    """K grasps for one click in one frame, best first when ranked (verified: lifters first)."""

    result: Prediction  # grasps, query point, click, geometric scores, timings, support, object points
    frame: RgbdFrame
    hand: CanonicalHand  # the hand the grasps are of
    meta: dict  # what prediction.json records: method, checkpoint, samples, steps, seed, verify

    @property
    def grasps(self) -> Grasps:
        """Camera frame, metres; ``landmarks`` (K, 21, 3) in OpenPose order."""
        return self.result.grasps

    @property
    def scores(self) -> np.ndarray | None:
        """(K,) geometric scores, higher is better; None when not ranked."""
        return self.result.grasps.score

    def to_mano_params(self) -> ManoParams:
        """The grasps as smplx MANO inputs (``hug_grasp.io.mano_params``, formats.md §3a)."""
        return mano_params(self.grasps, self.hand)

    def save(self, folder: str | os.PathLike[str]) -> dict:
        """Write hug predict's files into ``folder`` (grasps.grasps.npz, prediction.json,
        overlay.png, view3d.png, scene.glb); returns prediction.json's content."""
        from hug_grasp.prediction.outputs import save_prediction

        return save_prediction(Path(folder), self.result, self.frame, self.meta, hand=self.hand)


@dataclass(frozen=True)
class GraspModel:
    """A loaded predictor with the hand it grasps with (``load_model``)."""

    predictor: GraspPredictor  # the model on its engine, or the heuristic
    hand: CanonicalHand
    method: str
    checkpoint: dict  # checkpoint, checkpoint_origin, checkpoint_weights_sha256 (None for the heuristic)

    def predict(
        self,
        rgb: np.ndarray,
        depth: np.ndarray,
        K: np.ndarray,
        click: tuple[int, int],
        *,
        k: int = 16,
        steps: int = 50,
        seed: int = 0,
        rank: bool = True,
        verify: bool = False,
        T_world_camera: np.ndarray | None = None,
        name: str = "frame",
        workers: int = 1,
        work: str | os.PathLike[str] | None = None,
    ) -> GraspPrediction:
        """``k`` grasps of the object at pixel ``click`` (u, v): rgb (H, W, 3) uint8, depth (H, W)
        float metres (0 = invalid), K (3, 3) pinhole, T_world_camera (4, 4) or None (the
        frame's pose; it only says where up is in the pictures). The frame is checked as a file
        is (``io.rgbd_frame.rgbd_frame``); ``name`` names it in errors and outputs."""
        frame = rgbd_frame(rgb, depth, K, T_world_camera, path=name)
        return self.predict_frame(
            frame, click, k=k, steps=steps, seed=seed, rank=rank, verify=verify, workers=workers, work=work
        )

    def predict_frame(
        self,
        frame: RgbdFrame,
        click: tuple[int, int],
        *,
        k: int = 16,
        steps: int = 50,
        seed: int = 0,
        rank: bool = True,
        verify: bool = False,
        workers: int = 1,
        work: str | os.PathLike[str] | None = None,
    ) -> GraspPrediction:
        """As ``predict``, on a frame read by ``io.rgbd_frame.read_rgbd_frame``. With ``verify``
        the simulation's files go to ``work`` (``hug predict``: OUT/verify; a temporary folder,
        removed, when None)."""
        if k < 1 or steps < 1:
            raise InputError(f"k {k}, steps {steps}: expected at least 1 each")
        if verify:
            from hug_grasp.evaluation.aria2mesh import aria2mesh_command

            aria2mesh_command()  # before any work: an InputError naming the extra when missing
        result = predict_frame(self.predictor, frame, click, samples=k, steps=steps, seed=seed, rank=rank)
        meta = {"method": self.method, **self.checkpoint, "samples": k, "steps": steps, "seed": seed}
        if verify and work is None:
            with tempfile.TemporaryDirectory(prefix="hug-verify-") as tmp:
                result, meta["verify"] = _verified(result, self.hand.path, Path(tmp), workers, files=None)
        elif verify:
            work = Path(cast("str | os.PathLike[str]", work))  # not None: the branch above
            result, meta["verify"] = _verified(result, self.hand.path, work, workers, files=f"{work.name}/")
        return GraspPrediction(result, frame, self.hand, meta)


def load_model(
    checkpoint: str | os.PathLike[str] | None = None,
    *,
    method: str = "model",
    hand: str | os.PathLike[str] | None = None,
    engine: str = "auto",
    device: str = "cpu",
    precision: str = "auto",
    dinov2: str | os.PathLike[str] | None = None,
    guidance: float | None = None,
) -> GraspModel:
    """The grasp predictor ``hug predict`` runs.

    method "model": the checkpoint folder ``checkpoint``, else ``$HUG_CHECKPOINT``, else the
    shipped model, on ``engine`` ("auto", "numpy" or "torch"; ``prediction/loading.py``) and
    ``device``, sampling with ``guidance`` (None: the checkpoint's ``sampling.guidance``; a
    scale ≠ 1 needs a model trained with condition dropout); its hand is the checkpoint's.
    method "heuristic": the geometric baseline for the canonical hand ``hand`` (hand.npz).
    Raises ``InputError`` naming what is missing or wrong."""
    if method not in METHODS:
        raise InputError(f"method {method!r}: expected one of {', '.join(METHODS)}")
    if method == "heuristic":
        from hug_grasp.prediction.heuristic import HeuristicPredictor

        if hand is None:
            raise InputError("hand: the heuristic needs the canonical hand (hand.npz) to grasp with")
        canonical = load_canonical_hand(hand)
        return GraspModel(HeuristicPredictor(canonical), canonical, method, {"checkpoint": None})
    predictor = load_predictor(
        checkpoint, None if dinov2 is None else str(dinov2), device, precision, engine, guidance=guidance
    )
    folder, _ = checkpoint_origin(checkpoint)  # load_predictor checked it and its hand
    summary = {**checkpoint_summary(checkpoint), "guidance": predictor.guidance}
    return GraspModel(predictor, load_canonical_hand(cast(Path, folder) / "hand.npz"), method, summary)


def _verified(
    result: Prediction, hand_file: Path, work: Path, workers: int, *, files: str | None
) -> tuple[Prediction, dict]:
    """The prediction in its verified order and what prediction.json says of it (``verify``:
    counts, each sample's outcome in the new order, the protocol, ``files``: the folder of the
    simulation's files by name, None when they were temporary)."""
    from hug_grasp.evaluation.frame_verify import verify_prediction

    start = time.perf_counter()
    checked = verify_prediction(result, hand_file, work, workers=workers)
    if checked is None:
        return result, {"reason": "the frame shows too little of the object to complete it"}
    result = checked.apply(result)
    result.timing_s["verify"] = time.perf_counter() - start
    result.timing_s["total"] += result.timing_s["verify"]
    order = checked.order
    return result, {
        "lifted": int(checked.lifts.sum()),
        "lifts": checked.lifts[order].tolist(),
        "depth_in_estimate_m": checked.depth_m[order].round(5).tolist(),
        "sampled_index": order.tolist(),
        "estimate_volume_m3": round(checked.estimate_volume_m3, 8),
        "protocol": "aria2mesh defaults (hug.bench v1 protocol {}), MANO hand baked from the predictor's",
        "files": files,
    }
