"""DINOv2 ViT-B/14 with 4 registers, at 224 px: the frozen image backbone, in plain torch.

Shapes (B images, N = 16 x 16 patches of 14 px, D = 768, 12 heads, 12 blocks)::

    image (B, 3, 224, 224) -> patches (B, N, D) + pos_embed (1, N, D)
    tokens = [cls_token, reg_token x 4, patches]           (B, 1 + 4 + N, D)
    block:   x = x + ls1 * attn(norm1(x));  x = x + ls2 * mlp(norm2(x))
    out = norm(tokens)[:, 5:]                               (B, N, D)

The parameter names follow the common ViT layout (``patch_embed.proj``, ``blocks.i.attn.qkv``,
``blocks.i.ls1.gamma``, ...); the class token carries its own position and the registers carry
none, so the position table covers only the patches. ``from_official`` converts the key layout of
the official ``dinov2_vitb14_reg4_pretrain.pth``:

- ``mask_token`` is dropped (it is used only in DINOv2's masked pre-training);
- ``register_tokens`` becomes ``reg_token``;
- the class position, row 0 of the official ``pos_embed``, is added into ``cls_token``;
- the 37 x 37 patch-position grid (518 px) is resampled to 16 x 16 (bicubic, antialiased).

The same model as timm's ``vit_base_patch14_reg4_dinov2`` (a test cross-checks the two where
timm imports); written here so that the default install needs neither timm nor torchvision.
"""

from __future__ import annotations

import torch
from torch import nn

PATCH, GRID, DIM, DEPTH, HEADS, REGISTERS = 14, 16, 768, 12, 12, 4


class LayerScale(nn.Module):
    def __init__(self, dim: int, init: float = 1e-5) -> None:
        super().__init__()
        self.gamma = nn.Parameter(torch.full((dim,), init))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return x * self.gamma


class Attention(nn.Module):
    def __init__(self, dim: int, heads: int) -> None:
        super().__init__()
        self.heads = heads
        self.qkv = nn.Linear(dim, 3 * dim)
        self.proj = nn.Linear(dim, dim)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        b, n, d = x.shape
        q, k, v = self.qkv(x).reshape(b, n, 3, self.heads, d // self.heads).permute(2, 0, 3, 1, 4)
        out = nn.functional.scaled_dot_product_attention(q, k, v)  # (B, heads, N, d / heads)
        return self.proj(out.transpose(1, 2).reshape(b, n, d))


class Mlp(nn.Module):
    def __init__(self, dim: int, hidden: int) -> None:
        super().__init__()
        self.fc1 = nn.Linear(dim, hidden)
        self.act = nn.GELU()
        self.fc2 = nn.Linear(hidden, dim)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.fc2(self.act(self.fc1(x)))


class Block(nn.Module):
    def __init__(self, dim: int, heads: int) -> None:
        super().__init__()
        self.norm1 = nn.LayerNorm(dim, eps=1e-6)
        self.attn = Attention(dim, heads)
        self.ls1 = LayerScale(dim)
        self.norm2 = nn.LayerNorm(dim, eps=1e-6)
        self.mlp = Mlp(dim, 4 * dim)
        self.ls2 = LayerScale(dim)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = x + self.ls1(self.attn(self.norm1(x)))
        return x + self.ls2(self.mlp(self.norm2(x)))


class PatchEmbed(nn.Module):
    def __init__(self, dim: int) -> None:
        super().__init__()
        self.proj = nn.Conv2d(3, dim, PATCH, stride=PATCH)

    def forward(self, image: torch.Tensor) -> torch.Tensor:
        return self.proj(image).flatten(2).transpose(1, 2)  # (B, N, D)


class Dinov2ViT(nn.Module):
    """(B, 3, 224, 224) normalised image -> (B, 1 + 4 + 256, 768) tokens (``forward_features``)."""

    num_prefix_tokens = 1 + REGISTERS

    def __init__(self, dim: int = DIM, depth: int = DEPTH, heads: int = HEADS) -> None:
        super().__init__()
        self.embed_dim = dim
        self.cls_token = nn.Parameter(torch.zeros(1, 1, dim))
        self.reg_token = nn.Parameter(torch.zeros(1, REGISTERS, dim))
        self.pos_embed = nn.Parameter(torch.zeros(1, GRID * GRID, dim))
        self.patch_embed = PatchEmbed(dim)
        self.blocks = nn.Sequential(*(Block(dim, heads) for _ in range(depth)))
        self.norm = nn.LayerNorm(dim, eps=1e-6)

    def forward_features(self, image: torch.Tensor) -> torch.Tensor:
        patches = self.patch_embed(image) + self.pos_embed
        b = patches.shape[0]
        prefix = torch.cat([self.cls_token, self.reg_token], dim=1).expand(b, -1, -1)
        return self.norm(self.blocks(torch.cat([prefix, patches], dim=1)))


def from_official(state: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
    """An official DINOv2-reg checkpoint's state dict in this module's layout (see the module
    docstring); a state dict already in this layout passes through unchanged."""
    if "register_tokens" not in state:
        return dict(state)
    out = {
        k: v for k, v in state.items() if k not in ("mask_token", "register_tokens", "cls_token", "pos_embed")
    }
    pos = state["pos_embed"]  # (1, 1 + S*S, D): the class position, then the S x S patch grid
    out["reg_token"] = state["register_tokens"]
    out["cls_token"] = state["cls_token"] + pos[:, :1]
    out["pos_embed"] = resample_positions(pos[:, 1:], GRID)
    return out


def resample_positions(grid_positions: torch.Tensor, side: int) -> torch.Tensor:
    """(1, S*S, D) patch positions on an S x S grid -> (1, side*side, D), bicubic, antialiased."""
    n, d = grid_positions.shape[1:]
    s = round(n**0.5)
    if s * s != n:
        raise ValueError(f"pos_embed: {n} patch rows are not a square grid")
    if s == side:
        return grid_positions
    grid = grid_positions.reshape(1, s, s, d).permute(0, 3, 1, 2).float()
    grid = nn.functional.interpolate(
        grid, size=(side, side), mode="bicubic", antialias=True, align_corners=False
    )
    return grid.permute(0, 2, 3, 1).reshape(1, side * side, d).to(grid_positions.dtype)
