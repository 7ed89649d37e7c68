"""The flow transformer: DiT blocks with AdaLN-Zero and cross-attention to scene tokens.

Block (Peebles & Xie 2023; cross-attention placed as in PixArt-α):
  x += gate_msa · SelfAttn(modulate(LN(x), shift_msa, scale_msa))
  x += CrossAttn(x, scene)                     unmodulated, ungated, output projection zero-init
  x += gate_mlp · MLP(modulate(LN(x), shift_mlp, scale_mlp))
with the six shift/scale/gate vectors from SiLU → Linear(c), all zero-initialised, so every
block starts as the identity and the final layer outputs 0 (AdaLN-Zero).
"""

from __future__ import annotations

import torch
from torch import nn


def modulate(x: torch.Tensor, shift: torch.Tensor, scale: torch.Tensor) -> torch.Tensor:
    return x * (1 + scale[:, None]) + shift[:, None]


class Mlp(nn.Sequential):
    def __init__(self, dim: int, ratio: float = 4.0) -> None:
        hidden = int(dim * ratio)
        super().__init__(nn.Linear(dim, hidden), nn.GELU(approximate="tanh"), nn.Linear(hidden, dim))


class CrossAttention(nn.Module):
    def __init__(self, dim: int, heads: int, context_dim: int | None = None) -> None:
        super().__init__()
        self.attn = nn.MultiheadAttention(dim, heads, batch_first=True, kdim=context_dim, vdim=context_dim)

    def forward(self, x: torch.Tensor, context: torch.Tensor) -> torch.Tensor:
        return self.attn(x, context, context, need_weights=False)[0]


class DiTBlock(nn.Module):
    def __init__(self, dim: int, heads: int, mlp_ratio: float = 4.0) -> None:
        super().__init__()
        self.norm1 = nn.LayerNorm(dim, elementwise_affine=False, eps=1e-6)
        self.attn = nn.MultiheadAttention(dim, heads, batch_first=True)
        self.cross = CrossAttention(dim, heads)
        self.norm2 = nn.LayerNorm(dim, elementwise_affine=False, eps=1e-6)
        self.mlp = Mlp(dim, mlp_ratio)
        self.adaLN_modulation = nn.Sequential(nn.SiLU(), nn.Linear(dim, 6 * dim))

    def forward(self, x: torch.Tensor, c: torch.Tensor, scene: torch.Tensor) -> torch.Tensor:
        shift_msa, scale_msa, gate_msa, shift_mlp, scale_mlp, gate_mlp = self.adaLN_modulation(c).chunk(6, -1)
        h = modulate(self.norm1(x), shift_msa, scale_msa)
        x = x + gate_msa[:, None] * self.attn(h, h, h, need_weights=False)[0]
        x = x + self.cross(x, scene)
        return x + gate_mlp[:, None] * self.mlp(modulate(self.norm2(x), shift_mlp, scale_mlp))


class FinalLayer(nn.Module):
    """LayerNorm modulated by its own shift/scale, then one linear head per group token."""

    def __init__(self, dim: int, out_dims: tuple[int, ...]) -> None:
        super().__init__()
        self.norm = nn.LayerNorm(dim, elementwise_affine=False, eps=1e-6)
        self.adaLN_modulation = nn.Sequential(nn.SiLU(), nn.Linear(dim, 2 * dim))
        self.heads = nn.ModuleList(nn.Linear(dim, d) for d in out_dims)

    def forward(self, x: torch.Tensor, c: torch.Tensor) -> torch.Tensor:
        shift, scale = self.adaLN_modulation(c).chunk(2, -1)
        x = modulate(self.norm(x), shift, scale)
        return torch.cat([head(x[:, k]) for k, head in enumerate(self.heads)], -1)


def zero_init(module: nn.Module) -> None:
    for p in module.parameters():
        nn.init.zeros_(p)
