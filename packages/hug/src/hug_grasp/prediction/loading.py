"""Which checkpoint a prediction runs, and on which engine.

The checkpoint: ``--checkpoint``, else ``$HUG_CHECKPOINT``, else the model that ships with hug
(``hug_grasp.weights``), read and checked by ``io/checkpoint.load_checkpoint`` with the
canonical hand it carries.

The engine (``--engine``):
- ``numpy`` (``numpy_predictor.py``): the model's forward pass in NumPy, float32. It runs the
  CPU-sized configs (the small image encoder, or none) and never imports torch, whose import
  alone takes 1.5-2 s on a 2-core CPU: the headline command's floor otherwise.
- ``torch`` (``predictor.py``): any config, any device (``--device cuda``), bf16 (``--precision``).
- ``auto`` (the default): numpy for a CPU-sized config on the CPU at fp32 or auto precision,
  torch otherwise.
The two engines compute the same velocities (a test runs both on the same noise); their noise
comes from different generators, so the same ``--seed`` draws different samples.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from hug_grasp.errors import InputError
from hug_grasp.io.canonical_hand import CanonicalHand, load_canonical_hand
from hug_grasp.io.checkpoint import Checkpoint, load_checkpoint
from hug_grasp.model.config import HugConfig
from hug_grasp.weights import shipped_checkpoint

CHECKPOINT_ENV = "HUG_CHECKPOINT"
ENGINES = ("auto", "numpy", "torch")


def checkpoint_origin(folder: str | os.PathLike[str] | None) -> tuple[Path | None, str]:
    """Which checkpoint folder a prediction runs and where that choice came from: ("--checkpoint",
    ``$HUG_CHECKPOINT`` or "shipped"); (None, "none") when there is none."""
    if folder:
        return Path(folder), "--checkpoint"
    if os.environ.get(CHECKPOINT_ENV):
        return Path(os.environ[CHECKPOINT_ENV]), f"${CHECKPOINT_ENV}"
    shipped = shipped_checkpoint()
    return (shipped, "shipped") if shipped else (None, "none")


def checkpoint_summary(folder: str | os.PathLike[str] | None) -> dict:
    """What ``prediction.json`` says of the checkpoint a prediction ran: ``checkpoint`` (its
    folder), ``checkpoint_origin`` and ``checkpoint_weights_sha256`` (of model.safetensors, as
    its config.json records it)."""
    path, origin = checkpoint_origin(folder)
    digest = None
    if path is not None and (path / "config.json").is_file():  # checked when the model loaded
        digest = json.loads((path / "config.json").read_text()).get("files", {}).get("model.safetensors")
    return {
        "checkpoint": None if path is None else str(path),
        "checkpoint_origin": origin,
        "checkpoint_weights_sha256": digest,
    }


def open_checkpoint(folder: str | os.PathLike[str] | None) -> tuple[Checkpoint, CanonicalHand]:
    """The checkpoint a prediction runs (module docstring) and the hand it was trained for."""
    folder, _ = checkpoint_origin(folder)
    if not folder:
        raise InputError(
            f"checkpoint: expected a hug checkpoint folder (or ${CHECKPOINT_ENV}); "
            "this build ships no trained model",
            param="checkpoint",
        )
    ckpt = load_checkpoint(folder)
    if ckpt.hand_file is None:
        raise InputError(f"{Path(folder) / 'hand.npz'}: missing (the checkpoint must carry its hand)")
    hand = load_canonical_hand(ckpt.hand_file)
    if hand.checksum != ckpt.doc.get("hand_checksum"):
        raise InputError(f"{ckpt.hand_file}: checksum differs from the checkpoint's hand_checksum")
    return ckpt, hand


def numpy_runs(cfg: HugConfig) -> bool:
    """Whether the NumPy engine implements ``cfg`` (every config but the DINOv2 backbone's)."""
    return not (cfg.runs_image_encoder and cfg.image_encoder == "dinov2")


def load_predictor(
    folder: str | os.PathLike[str] | None,
    dinov2: str | None = None,
    device: str = "cpu",
    precision: str = "auto",
    engine: str = "auto",
    *,
    guidance: float | None = None,
):
    """The model predictor of a checkpoint on ``engine`` (module docstring), sampling with
    ``guidance`` (None: the checkpoint's ``sampling.guidance``, 1 when it has none)."""
    if engine not in ENGINES:
        raise InputError(f"engine: expected one of {', '.join(ENGINES)}, got {engine!r}", param="engine")
    ckpt, hand = open_checkpoint(folder)
    on_numpy = numpy_runs(ckpt.config) and device == "cpu" and precision in ("auto", "fp32")
    if engine == "numpy" and not on_numpy:
        raise InputError(
            "engine numpy: runs CPU-sized configs (not the DINOv2 backbone) on device cpu at "
            f"fp32; got image encoder {ckpt.config.image_encoder!r}, device {device}, "
            f"precision {precision} (use engine torch)",
            param="engine",
        )
    if engine == "numpy" or (engine == "auto" and on_numpy):
        from hug_grasp.prediction.numpy_predictor import NumpyPredictor

        return NumpyPredictor.from_checkpoint(ckpt, hand, guidance=guidance)
    from hug_grasp.prediction.predictor import Predictor, torch_device

    torch_device(device)  # before the model is built: a device this torch lacks is one line
    return Predictor.from_checkpoint(ckpt, hand, dinov2, device, precision, guidance=guidance)
