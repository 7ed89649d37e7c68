"""Embeddings of continuous inputs: random Fourier features of points, and of the flow time."""

from __future__ import annotations

import math
from typing import cast

import torch
from torch import nn


class FourierFeatures(nn.Module):
    """γ(x) = [sin(2π B x), cos(2π B x)] with B ~ N(0, scale²) fixed (Tancik et al. 2020).

    ``B`` is drawn from a seeded generator and stored as a buffer, so checkpoints carry it."""

    B: torch.Tensor  # a buffer

    def __init__(self, in_dim: int = 3, mapping_size: int = 256, scale: float = 1.0, seed: int = 0) -> None:
        super().__init__()
        g = torch.Generator().manual_seed(seed)
        self.register_buffer("B", torch.randn(mapping_size, in_dim, generator=g) * scale)
        self.out_dim = 2 * mapping_size

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        proj = 2 * math.pi * x @ self.B.T
        return torch.cat([proj.sin(), proj.cos()], -1)


class TimestepEmbedder(nn.Module):
    """DiT's embedder: [cos(t f), sin(t f)] over 128 log-spaced frequencies, then an MLP.

    Flow time t ∈ [0, 1] is scaled by 1000 first, as diffusers does, so the frequencies vary."""

    freqs: torch.Tensor  # a buffer

    def __init__(self, dim: int, frequency_size: int = 256, t_scale: float = 1000.0) -> None:
        super().__init__()
        half = frequency_size // 2
        self.register_buffer("freqs", torch.exp(-math.log(10_000.0) * torch.arange(half) / half))
        self.t_scale = t_scale
        self.mlp = nn.Sequential(nn.Linear(frequency_size, dim), nn.SiLU(), nn.Linear(dim, dim))

    def forward(self, t: torch.Tensor) -> torch.Tensor:
        # In float32 even when the MLP runs in bf16: t * 1000 needs the mantissa.
        args = (t.float() * self.t_scale)[:, None] * self.freqs[None].float()
        features = torch.cat([args.cos(), args.sin()], -1)
        return self.mlp(features.to(cast(nn.Linear, self.mlp[0]).weight.dtype))
