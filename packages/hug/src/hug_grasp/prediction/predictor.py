"""A trained model ready to predict on torch: checkpoint -> grasps of the canonical hand,
camera frame (the torch engine, ``prediction/loading.py``; any config, any device).

The scene is encoded once per (frame, click) and the K flows run as one batch of 50 Euler steps
(``HugModel.sample``); the sampled states go the NumPy engine's way from there
(``numpy_predictor.grasps_from_states``: denormalised, decoded, posed with the checkpoint's own
hand), so the two engines differ only in what computes the flow.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import torch

from hug_grasp.data.samples import SampleParams, to_model_frame
from hug_grasp.errors import InputError
from hug_grasp.hand.posing import HandPosing
from hug_grasp.io.canonical_hand import CanonicalHand
from hug_grasp.io.checkpoint import BACKBONE_PREFIX, Checkpoint
from hug_grasp.model.hug_model import HugModel
from hug_grasp.prediction.numpy_predictor import grasps_from_states


def torch_device(name: str | torch.device) -> torch.device:
    """``name`` ("cpu", "cuda", "cuda:1", "mps", ...) as a device this torch build and machine
    can compute on.

    Raises ``InputError`` naming ``device`` when ``name`` is not a device, when this torch is a
    build without it (a CPU wheel asked for CUDA), or when the machine has no such device (no
    visible GPU, an index past the GPUs present)."""
    try:
        device = torch.device(name)
    except (RuntimeError, TypeError):
        raise InputError(f"device {name}: expected cpu, cuda, cuda:N or mps", param="device") from None
    if device.type == "cpu":
        return device
    if device.type == "cuda" and torch.version.cuda is None:
        raise InputError(
            f"device {name}: this torch ({torch.__version__}) is built without CUDA; install a CUDA "
            "build (packages/hug/README.md, GPU) or use device cpu",
            param="device",
        )
    if device.type == "cuda" and (count := torch.cuda.device_count()) <= (device.index or 0):
        raise InputError(
            f"device {name}: {count} CUDA device(s) visible to torch {torch.__version__} "
            f"(CUDA {torch.version.cuda}); check nvidia-smi and CUDA_VISIBLE_DEVICES",
            param="device",
        )
    if device.type == "mps" and not torch.backends.mps.is_available():
        raise InputError(
            f"device {name}: this machine or torch build has no MPS (Apple GPU) backend", param="device"
        )
    try:
        torch.empty(1, device=device)
    except (RuntimeError, AssertionError) as exc:  # a backend this build or machine lacks (xpu, ...)
        reason = str(exc).split(". ")[0].splitlines()[0][:160]
        raise InputError(
            f"device {name}: not usable with torch {torch.__version__} here ({reason})", param="device"
        ) from None
    return device


def native_bf16(device: torch.device) -> bool:
    """Whether ``device`` has bf16 matrix units (CUDA Ampere+, x86 with AVX512-BF16 or AMX)."""
    if device.type == "cuda":
        return torch.cuda.is_bf16_supported()
    return (
        device.type == "cpu"
        and torch.backends.mkldnn.is_available()
        and bool(torch.ops.mkldnn._is_mkldnn_bf16_supported())
    )


@dataclass
class Predictor:
    model: HugModel
    state_mean: np.ndarray  # (99,) float32: the checkpoint's normalisation statistics
    state_std: np.ndarray  # (99,) float32
    posing: HandPosing
    hand_checksum: str
    side: str
    device: torch.device = field(default_factory=lambda: torch.device("cpu"))
    hand: CanonicalHand | None = None  # the checkpoint's hand (for retargeting its grasps)
    guidance: float = 1.0  # HugModel.sample's guidance scale (1: none)

    @classmethod
    def from_checkpoint(
        cls,
        ckpt: Checkpoint,
        hand: CanonicalHand,
        dinov2: str | None = None,
        device: str | torch.device = "cpu",
        precision: str = "auto",
        *,
        guidance: float | None = None,
    ) -> Predictor:
        """The model of ``ckpt`` (``prediction/loading.open_checkpoint``) for ``hand``; the DINOv2
        backbone comes from ``dinov2``. ``precision`` "bf16" runs the flow transformer's weights
        in bfloat16 (the state stays float32); "auto" picks it where the device computes bf16
        natively. ``guidance``: the scale to sample with; None: the checkpoint's
        (``Checkpoint.sampling_guidance``)."""
        model = HugModel(ckpt.config, dinov2, load_dinov2=ckpt.config.image_encoder == "dinov2")
        weights = {k: torch.from_numpy(v) for k, v in ckpt.weights.items()}
        missing, unexpected = model.load_state_dict(weights, strict=False)
        missing = [k for k in missing if not k.startswith(BACKBONE_PREFIX)]
        if missing or unexpected:
            raise InputError(
                f"{ckpt.folder / 'model.safetensors'}: weights do not match the config "
                f"({len(missing)} missing, {len(unexpected)} unexpected, e.g. "
                f"{(missing + unexpected)[0]})"
            )
        device = torch_device(device)
        if precision == "bf16" or (precision == "auto" and native_bf16(device)):
            model.flow.to(torch.bfloat16)
        return cls(
            model.to(device).eval(),
            ckpt.state_mean,
            ckpt.state_std,
            HandPosing(hand),
            hand.checksum,
            hand.side,
            device,
            hand,
            ckpt.sampling_guidance(guidance),
        )

    @property
    def sample_params(self) -> SampleParams:
        return self.model.cfg.sample_params()

    @torch.no_grad()
    def sample_grasps(
        self, inputs: dict[str, np.ndarray], samples: int, steps: int = 50, seed: int = 0
    ) -> dict[str, np.ndarray]:
        """K grasps for one view's inputs (``data.samples.make_inputs``, camera frame, with
        ``up`` for a gravity-frame model): camera-frame wrist positions, rotations and
        landmarks, float64."""
        inputs = to_model_frame(inputs, inputs.get("up"), self.model.cfg.frame)
        batch = {k: torch.from_numpy(v)[None].to(self.device) for k, v in inputs.items()}
        gen = torch.Generator(device=self.device).manual_seed(seed)
        z = self.model.sample(batch, samples=samples, steps=steps, generator=gen, guidance=self.guidance)[0]
        z = z.float().cpu().numpy()
        return grasps_from_states(z, inputs, mean=self.state_mean, std=self.state_std, posing=self.posing)
