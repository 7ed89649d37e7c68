"""A trained model ready to predict: checkpoint -> grasps of the canonical hand, camera frame.

The scene is encoded once per (frame, click) and the K flows run as one batch of 50 Euler steps
(``HugModel.sample``); the 99-d states are denormalised with the checkpoint's statistics and
posed with the checkpoint's own hand to give landmarks.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

from hug_grasp.data.grasp_state import decode
from hug_grasp.data.normalise import Normaliser
from hug_grasp.data.samples import SampleParams, make_inputs
from hug_grasp.errors import InputError
from hug_grasp.hand.kinematics import HandKinematics
from hug_grasp.inference.ranking import GeometricScore, geometric_scores
from hug_grasp.inference.support import object_points, points_to_grasp
from hug_grasp.io.canonical_hand import CanonicalHand, load_canonical_hand
from hug_grasp.io.checkpoint import BACKBONE_PREFIX, load_checkpoint
from hug_grasp.io.grasps import Grasps
from hug_grasp.io.rgbd_frame import ModelView, RgbdFrame, model_view
from hug_grasp.model.hug_model import HugModel
from hug_grasp.weights import shipped_checkpoint

CHECKPOINT_ENV = "HUG_CHECKPOINT"


def native_bf16(device: torch.device) -> bool:
    """Whether ``device`` has bf16 matrix units (CUDA Ampere+, x86 with AVX512-BF16 or AMX)."""
    if device.type == "cuda":
        return torch.cuda.is_bf16_supported()
    return (
        device.type == "cpu"
        and torch.backends.mkldnn.is_available()
        and bool(torch.ops.mkldnn._is_mkldnn_bf16_supported())
    )


def view_inputs(view: ModelView, params: SampleParams, seed: int, device: torch.device) -> dict:
    """A batch of one: the model inputs of ``view`` (the query at its click, the point crop)."""
    sample = make_inputs(
        view.image, view.depth, view.K, view.click, params, np.random.default_rng(seed), "--click"
    )
    return {k: v[None].to(device) for k, v in sample.items()}


@dataclass
class Predictor:
    model: HugModel
    normaliser: Normaliser
    kin: HandKinematics
    hand_checksum: str
    side: str
    device: torch.device = field(default_factory=lambda: torch.device("cpu"))
    hand: CanonicalHand | None = None  # the checkpoint's hand (for retargeting its grasps)

    @classmethod
    def from_checkpoint(
        cls,
        folder: str | os.PathLike[str] | None,
        dinov2: str | None = None,
        device: str | torch.device = "cpu",
        precision: str = "auto",
    ) -> Predictor:
        """Load ``folder`` (else ``$HUG_CHECKPOINT``, else the shipped model, ``hug_grasp.weights``);
        the DINOv2 backbone comes from ``dinov2``.
        ``precision`` "bf16" runs the flow transformer's weights in bfloat16 (the state stays
        float32); "auto" picks it where the device computes bf16 natively."""
        folder = folder or os.environ.get(CHECKPOINT_ENV) or shipped_checkpoint()
        if not folder:
            raise InputError(
                f"--checkpoint: expected a hug checkpoint folder (or ${CHECKPOINT_ENV}); "
                "this build ships no trained model"
            )
        ckpt = load_checkpoint(folder)
        if ckpt.hand_file is None:
            raise InputError(f"{Path(folder) / 'hand.npz'}: missing (the checkpoint must carry its hand)")
        hand = load_canonical_hand(ckpt.hand_file)
        if hand.checksum != ckpt.doc.get("hand_checksum"):
            raise InputError(f"{ckpt.hand_file}: checksum differs from the checkpoint's hand_checksum")
        model = HugModel(ckpt.config, dinov2, load_dinov2=ckpt.config.image_encoder == "dinov2")
        missing, unexpected = model.load_state_dict(ckpt.weights, strict=False)
        missing = [k for k in missing if not k.startswith(BACKBONE_PREFIX)]
        if missing or unexpected:
            raise InputError(
                f"{Path(folder) / 'model.safetensors'}: weights do not match the config "
                f"({len(missing)} missing, {len(unexpected)} unexpected, e.g. "
                f"{(missing + unexpected)[0]})"
            )
        device = torch.device(device)
        if precision == "bf16" or (precision == "auto" and native_bf16(device)):
            model.flow.to(torch.bfloat16)
        return cls(
            model.to(device).eval(),
            ckpt.normaliser,
            HandKinematics(hand).to(device),
            hand.checksum,
            hand.side,
            device,
            hand,
        )

    @property
    def sample_params(self) -> SampleParams:
        cfg = self.model.cfg
        return SampleParams(n_points=cfg.num_points, radius_m=cfg.crop_radius_m, random_query=False)

    def inputs(self, view: ModelView, seed: int = 0) -> dict:
        return view_inputs(view, self.sample_params, seed, self.device)

    @torch.no_grad()
    def sample_grasps(
        self, batch: dict, samples: int, steps: int = 50, seed: int = 0
    ) -> dict[str, torch.Tensor]:
        """K grasps for one scene: camera-frame wrist positions, rotations and landmarks."""
        gen = torch.Generator(device=self.device).manual_seed(seed)
        z = self.model.sample(batch, samples=samples, steps=steps, generator=gen)[0]
        state = self.normaliser.denormalise(z.float())
        translation, rot, fingers = decode(state)
        wrist = translation + batch["query"]
        return {
            "wrist_position": wrist,
            "wrist_rotation": rot,
            "finger_rotations": fingers,
            "landmarks": self.kin(wrist, rot, fingers),
        }


@dataclass
class Prediction:
    grasps: Grasps  # camera frame, best first when ranked
    query_point: np.ndarray  # (3,) camera frame, metres
    click: tuple[int, int]  # source-image pixel
    scores: list[GeometricScore] | None
    timing_s: dict[str, float]


def predict_frame(
    predictor: Predictor,
    frame: RgbdFrame,
    click: tuple[int, int],
    samples: int = 16,
    steps: int = 50,
    seed: int = 0,
    rank: bool = False,
    check_support: bool = True,
) -> Prediction:
    """K grasps of the object under ``click`` in ``frame``; ``rank`` sorts them by the geometric
    score against the observed depth (best first) instead of sampling order. A click on the
    support surface is an ``InputError`` (``inference/support.py``), whatever the method, unless
    ``check_support`` is off (benchmark clicks come from object masks)."""
    start = time.perf_counter()
    view = model_view(frame, click)
    batch = predictor.inputs(view, seed)
    query, points = (batch[key][0].double().cpu().numpy() for key in ("query", "points"))
    # The clicked object's observed points: an InputError when the click is on the support.
    target = object_points(query, points, seed) if check_support else None
    prepared = time.perf_counter()
    out = {
        k: v.cpu().numpy().astype(np.float64)
        for k, v in predictor.sample_grasps(batch, samples, steps, seed).items()
    }
    sampled = time.perf_counter()
    scores = None
    if rank:
        if target is None:  # benchmark clicks: the support test may not refuse them
            target = points_to_grasp(query, points, seed)
        scores = geometric_scores(out["landmarks"], frame.depth, frame.K, target)
        order = np.argsort([-s.score for s in scores], kind="stable")
        out = {k: v[order] for k, v in out.items()}
        scores = [scores[i] for i in order]
    name = frame.object_at(*click)
    grasps = Grasps(
        **out,
        frame="camera",
        hand_checksum=predictor.hand_checksum,
        side=predictor.side,
        T_world_camera=frame.T_world_camera if frame.T_world_camera is not None else np.eye(4),
        object_id=None if name is None else np.array([name] * samples),
        view_id=np.array([frame.path.stem] * samples),
        score=None if scores is None else np.array([s.score for s in scores]),
    )
    timing = {"prepare": prepared - start, "sample": sampled - prepared, "total": time.perf_counter() - start}
    return Prediction(grasps, batch["query"][0].cpu().numpy().astype(np.float64), click, scores, timing)
