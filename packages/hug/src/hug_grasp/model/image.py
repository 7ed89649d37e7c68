"""Image encoders producing a 16 x 16 grid of patch features from the 224 x 224 image.

- ``Dinov2Encoder``: DINOv2 ViT-B/14 with 4 registers at 224 (16 x 16 patches of 14 px;
  ``model/vit.py``), frozen, with weights from a local file: the official
  ``dinov2_vitb14_reg4_pretrain.pth`` key layout (or timm's) is converted by ``vit.from_official``
  (mask token dropped, registers renamed, the class position folded into the class token, the
  37 x 37 position grid resampled to 16 x 16). Nothing is downloaded; a missing file is a clear
  error, and the file is read without unpickling code (``torch.load(weights_only=True)``).
- ``SmallImageEncoder``: a small trainable conv net with the same output, for CPU configs/tests.
Both take uint8 or [0, 1] RGB and apply ImageNet normalisation themselves.
"""

from __future__ import annotations

import os
import pickle
from pathlib import Path

import torch
from torch import nn

from hug_grasp.errors import InputError
from hug_grasp.model.vit import Dinov2ViT, from_official

IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)
DINOV2_ENV = "HUG_DINOV2"


class _Normalise(nn.Module):
    mean: torch.Tensor  # buffers
    std: torch.Tensor

    def __init__(self) -> None:
        super().__init__()
        self.register_buffer("mean", torch.tensor(IMAGENET_MEAN)[:, None, None])
        self.register_buffer("std", torch.tensor(IMAGENET_STD)[:, None, None])

    def forward(self, image: torch.Tensor) -> torch.Tensor:
        x = image.float() / 255.0 if image.dtype == torch.uint8 else image
        return (x - self.mean) / self.std


class SmallImageEncoder(nn.Module):
    """Three conv stages (224 -> 56 px), pooled to the 16 x 16 patch grid: (B, dim, 16, 16)."""

    def __init__(self, dim: int = 128) -> None:
        super().__init__()
        self.normalise = _Normalise()
        layers, c = [], 3
        for width, stride in ((32, 2), (64, 2), (dim, 1)):
            layers += [nn.Conv2d(c, width, 3, stride=stride, padding=1), nn.GroupNorm(8, width), nn.GELU()]
            c = width
        self.body = nn.Sequential(*layers)
        self.project = nn.Conv2d(dim, dim, 1)
        self.dim = dim

    def forward(self, image: torch.Tensor) -> torch.Tensor:
        features = self.body(self.normalise(image))
        return self.project(nn.functional.adaptive_avg_pool2d(features, 16))


class Dinov2Encoder(nn.Module):
    """Frozen DINOv2-B/14 with 4 registers; (B, 3, 224, 224) -> (B, 768, 16, 16) patch features."""

    def __init__(self, weights: str | os.PathLike[str] | None, load: bool = True) -> None:
        super().__init__()
        self.normalise = _Normalise()
        self.vit = Dinov2ViT()
        self.dim = self.vit.embed_dim
        if load:
            path = Path(weights or os.environ.get(DINOV2_ENV, ""))
            if not str(weights or os.environ.get(DINOV2_ENV, "")) or not path.is_file():
                raise InputError(
                    f"dinov2: expected the DINOv2-B/14-reg4 weights file (or ${DINOV2_ENV}); "
                    f"got {str(path) if str(path) != '.' else 'nothing'}",
                    param="dinov2",
                )
            self.vit.load_state_dict(read_dinov2_weights(path, set(self.vit.state_dict())))
        self.vit.requires_grad_(False)
        self.vit.eval()

    def train(self, mode: bool = True) -> Dinov2Encoder:
        super().train(mode)
        self.vit.eval()  # frozen: never in training mode
        return self

    def forward(self, image: torch.Tensor) -> torch.Tensor:
        with torch.no_grad():
            tokens = self.vit.forward_features(self.normalise(image))[:, self.vit.num_prefix_tokens :]
        b, n, c = tokens.shape
        side = round(n**0.5)
        return tokens.transpose(1, 2).reshape(b, c, side, side)


def read_dinov2_weights(path: Path, expected: set[str]) -> dict[str, torch.Tensor]:
    """The backbone's state dict (keys ``expected``) from an official (or already converted)
    DINOv2-B/14-reg4 file."""
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError:  # objects other than tensors: never unpickled
        raise InputError(
            f"{path}: holds pickled objects other than tensors; refused (not DINOv2 weights)"
        ) from None
    except Exception as exc:  # a truncated or foreign file
        raise InputError(f"{path}: not a readable torch weights file ({type(exc).__name__})") from None
    state = state.get("model", state) if isinstance(state, dict) else state
    try:
        converted = from_official(state)
    except (KeyError, ValueError, RuntimeError) as exc:
        raise InputError(f"{path}: not DINOv2-B/14-reg4 weights ({exc})") from None
    missing, extra = expected - set(converted), set(converted) - expected
    if missing or extra:
        names = sorted(missing)[:3] + sorted(extra)[:3]
        raise InputError(f"{path}: not DINOv2-B/14-reg4 weights (keys differ: {', '.join(names)})")
    return converted
