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


def per_row(modulation: torch.Tensor, rows: int) -> torch.Tensor:
    """Modulations computed once per scene (sampling: every sample shares the flow time) are
    repeated for the scene's consecutive rows."""
    return modulation if len(modulation) == rows else modulation.repeat_interleave(rows // len(modulation), 0)


class Mlp(nn.Sequential):
    def __init__(self, dim: int, ratio: float = 4.0) -> None:
        hidden = int(dim * ratio)
        super().__init__(nn.Linear(dim, hidden), nn.GELU(approximate="tanh"), nn.Linear(hidden, dim))


class CrossAttention(nn.Module):
    """Multi-head attention from the state tokens to the scene tokens, with the scene's keys and
    values computed once per scene (``keys_values``) and shared by all of its samples.

    The weights are those of an ``nn.MultiheadAttention`` (packed q/k/v projection); the result
    equals ``attn(x, context, context)`` when every sample has its own copy of the scene."""

    def __init__(self, dim: int, heads: int) -> None:
        super().__init__()
        self.attn = nn.MultiheadAttention(dim, heads, batch_first=True)
        self.heads = heads

    def _split(self, x: torch.Tensor) -> torch.Tensor:  # (b, n, d) -> (b, heads, n, d / heads)
        return x.unflatten(-1, (self.heads, -1)).transpose(1, 2)

    def keys_values(self, context: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        d = self.attn.embed_dim
        w, b = self.attn.in_proj_weight, self.attn.in_proj_bias
        k = nn.functional.linear(context, w[d : 2 * d], b[d : 2 * d])
        v = nn.functional.linear(context, w[2 * d :], b[2 * d :])
        return self._split(k), self._split(v)

    def forward(self, x: torch.Tensor, kv: tuple[torch.Tensor, torch.Tensor]) -> torch.Tensor:
        """x (b * S, N, d) for S samples of each of the b scenes in ``kv``."""
        k, v = kv
        n_total, n, d = x.shape
        b = k.shape[0]
        w, bias = self.attn.in_proj_weight, self.attn.in_proj_bias
        # The S samples' queries of one scene attend independently: fold them into one sequence.
        q = self._split(nn.functional.linear(x, w[:d], bias[:d]).reshape(b, n_total // b * n, d))
        out = nn.functional.scaled_dot_product_attention(q, k, v)
        return self.attn.out_proj(out.transpose(1, 2).reshape(n_total, n, d))


class DiTBlock(nn.Module):
    def __init__(self, dim: int, heads: int, mlp_ratio: float = 4.0) -> None:
        super().__init__()
        self.norm1 = nn.LayerNorm(dim, elementwise_affine=False, eps=1e-6)
        self.attn = nn.MultiheadAttention(dim, heads, batch_first=True)
        self.cross = CrossAttention(dim, heads)
        self.norm2 = nn.LayerNorm(dim, elementwise_affine=False, eps=1e-6)
        self.mlp = Mlp(dim, mlp_ratio)
        self.adaLN_modulation = nn.Sequential(nn.SiLU(), nn.Linear(dim, 6 * dim))

    def forward(
        self, x: torch.Tensor, c: torch.Tensor, kv: tuple[torch.Tensor, torch.Tensor]
    ) -> torch.Tensor:
        """x (B, N, dim) state tokens, c (B or B / S, dim) conditioning, ``kv`` the scene's
        keys/values."""
        modulation = per_row(self.adaLN_modulation(c), len(x))
        shift_msa, scale_msa, gate_msa, shift_mlp, scale_mlp, gate_mlp = modulation.chunk(6, -1)
        h = modulate(self.norm1(x), shift_msa, scale_msa)
        x = x + gate_msa[:, None] * self.attn(h, h, h, need_weights=False)[0]
        x = x + self.cross(x, kv)
        return x + gate_mlp[:, None] * self.mlp(modulate(self.norm2(x), shift_mlp, scale_mlp))


class FinalLayer(nn.Module):
    """LayerNorm modulated by its own shift/scale, then one linear head per group token."""

    def __init__(self, dim: int, out_dims: tuple[int, ...]) -> None:
        super().__init__()
        self.norm = nn.LayerNorm(dim, elementwise_affine=False, eps=1e-6)
        self.adaLN_modulation = nn.Sequential(nn.SiLU(), nn.Linear(dim, 2 * dim))
        self.heads = nn.ModuleList(nn.Linear(dim, d) for d in out_dims)

    def forward(self, x: torch.Tensor, c: torch.Tensor) -> torch.Tensor:
        shift, scale = per_row(self.adaLN_modulation(c), len(x)).chunk(2, -1)
        x = modulate(self.norm(x), shift, scale)
        return torch.cat([head(x[:, k]) for k, head in enumerate(self.heads)], -1)


def zero_init(module: nn.Module) -> None:
    for p in module.parameters():
        nn.init.zeros_(p)
