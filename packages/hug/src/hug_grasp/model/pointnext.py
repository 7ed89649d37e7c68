"""PointNeXt segmentation U-Net in pure PyTorch (Qian et al. 2022; openpoints' layout).

The operators follow openpoints' CUDA kernels so that the network behaves the same on any
device: farthest-point sampling starts at index 0 and keeps squared distances; the ball query
keeps the *first* K support points (in index order) within the radius and pads with the first.
Grouped offsets are divided by the radius ('dp_fj'), so metric radii work on metric clouds.

Layers (channels first, features ``(B, C, N)``, points ``(B, N, 3)`` metres):
- stem: one 1x1 conv with bias, no norm or activation;
- set abstraction (stride s): FPS to N/s centroids, ball query, conv2d(C_in+3 -> C_out)+BN+ReLU,
  max over neighbours;
- InvResMLP: local aggregation (as above, C -> C), conv1d C -> 4C +BN+ReLU, conv1d 4C -> C +BN,
  identity added, ReLU;
- feature propagation: 3-NN inverse-distance interpolation (Euclidean), concatenated with the
  skip features, two conv1d+BN+ReLU.
With PointNeXt-B depth (blocks [1, 2, 3, 2, 2], strides [1, 4, 4, 4, 4]) at width 64 and 6 input
channels this has 15,259,072 parameters (the notes' arithmetic; checked by the tests).
"""

from __future__ import annotations

from typing import cast

import torch
from torch import nn

from hug_grasp.model.config import PointNeXtConfig


def farthest_point_sample(xyz: torch.Tensor, m: int) -> torch.Tensor:
    """(B, N, 3) -> (B, m) indices; starts at index 0, like the CUDA kernel."""
    b, n, _ = xyz.shape
    idx = torch.zeros(b, m, dtype=torch.long, device=xyz.device)
    dist = torch.full((b, n), float("inf"), device=xyz.device, dtype=xyz.dtype)
    last = torch.zeros(b, dtype=torch.long, device=xyz.device)
    batch = torch.arange(b, device=xyz.device)
    for k in range(1, m):
        d = ((xyz - xyz[batch, last][:, None]) ** 2).sum(-1)
        dist = torch.minimum(dist, d)
        last = dist.argmax(1)
        idx[:, k] = last
    return idx


def ball_query(support: torch.Tensor, centers: torch.Tensor, radius: float, k: int) -> torch.Tensor:
    """(B, N, 3), (B, M, 3) -> (B, M, k) indices of the first k support points (index order)
    within ``radius`` of each center, padded with the first one found."""
    n = support.shape[1]
    d2 = torch.cdist(centers, support) ** 2
    order = torch.arange(n, device=support.device).expand_as(d2)
    ranked = torch.where(d2 < radius * radius, order, torch.full_like(order, n))
    first = ranked.topk(min(k, n), dim=-1, largest=False).values  # the k smallest indices, sorted
    first = torch.where(first == n, first[..., :1], first)
    if first.shape[-1] < k:
        first = torch.cat([first, first[..., :1].expand(*first.shape[:-1], k - first.shape[-1])], -1)
    return first


def _gather(values: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
    """values (B, N, C), idx (B, M, K) -> (B, M, K, C)."""
    b, m, k = idx.shape
    flat = idx.reshape(b, m * k, 1).expand(-1, -1, values.shape[-1])
    return values.gather(1, flat).reshape(b, m, k, values.shape[-1])


def group(
    xyz: torch.Tensor, feats: torch.Tensor, centers: torch.Tensor, radius: float, k: int
) -> torch.Tensor:
    """'dp_fj' grouping: (B, C+3, M, K) of [offsets / radius, neighbour features]."""
    idx = ball_query(xyz, centers, radius, k)
    dp = (_gather(xyz, idx) - centers[:, :, None]) / radius
    fj = _gather(feats.transpose(1, 2), idx)
    return torch.cat([dp, fj], -1).permute(0, 3, 1, 2)


class ConvBN(nn.Sequential):
    def __init__(self, c_in: int, c_out: int, dims: int = 1, act: bool = True) -> None:
        conv, norm = (nn.Conv1d, nn.BatchNorm1d) if dims == 1 else (nn.Conv2d, nn.BatchNorm2d)
        layers: list[nn.Module] = [conv(c_in, c_out, 1, bias=False), norm(c_out)]
        if act:
            layers.append(nn.ReLU(inplace=True))
        super().__init__(*layers)


class SetAbstraction(nn.Module):
    def __init__(self, c_in: int, c_out: int, stride: int, radius: float, nsample: int) -> None:
        super().__init__()
        self.stride, self.radius, self.nsample = stride, radius, nsample
        self.mlp = ConvBN(c_in + 3, c_out, dims=2)

    def forward(self, xyz: torch.Tensor, feats: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        idx = farthest_point_sample(xyz, xyz.shape[1] // self.stride)
        centers = xyz.gather(1, idx[..., None].expand(-1, -1, 3))
        grouped = group(xyz, feats, centers, self.radius, self.nsample)
        return centers, self.mlp(grouped).amax(-1)


class InvResMLP(nn.Module):
    def __init__(self, c: int, radius: float, nsample: int, expansion: int = 4) -> None:
        super().__init__()
        self.radius, self.nsample = radius, nsample
        self.local = ConvBN(c + 3, c, dims=2)
        self.pw = nn.Sequential(ConvBN(c, c * expansion), ConvBN(c * expansion, c, act=False))
        self.act = nn.ReLU(inplace=True)

    def forward(self, xyz: torch.Tensor, feats: torch.Tensor) -> torch.Tensor:
        local = self.local(group(xyz, feats, xyz, self.radius, self.nsample)).amax(-1)
        return self.act(self.pw(local) + feats)


class FeaturePropagation(nn.Module):
    def __init__(self, c_in: int, c_out: int) -> None:
        super().__init__()
        self.mlp = nn.Sequential(ConvBN(c_in, c_out), ConvBN(c_out, c_out))

    def forward(
        self, fine_xyz: torch.Tensor, coarse_xyz: torch.Tensor, fine: torch.Tensor, coarse: torch.Tensor
    ) -> torch.Tensor:
        d, idx = torch.cdist(fine_xyz, coarse_xyz).topk(3, dim=-1, largest=False)
        w = 1.0 / (d + 1e-8)
        w = w / w.sum(-1, keepdim=True)
        interp = (_gather(coarse.transpose(1, 2), idx) * w[..., None]).sum(2).transpose(1, 2)
        return self.mlp(torch.cat([interp, fine], 1))


class PointNeXt(nn.Module):
    """Encoder-decoder; returns the points and features of every level (finest first), decoded
    from the deepest level up to ``decode_to`` (finer levels keep their encoder features)."""

    def __init__(self, cfg: PointNeXtConfig | None = None) -> None:
        super().__init__()
        self.cfg = cfg = cfg or PointNeXtConfig()
        widths = [cfg.width * 2**k for k in range(len(cfg.blocks))]
        self.stem = nn.Conv1d(cfg.in_channels, widths[0], 1, bias=True)
        self.stem_blocks = nn.ModuleList(
            InvResMLP(widths[0], cfg.radius, cfg.nsample) for _ in range(cfg.blocks[0] - 1)
        )
        self.down = nn.ModuleList()
        self.stages = nn.ModuleList()
        r = cfg.radius
        for k in range(1, len(cfg.blocks)):
            self.down.append(SetAbstraction(widths[k - 1], widths[k], cfg.strides[k], r, cfg.nsample))
            self.stages.append(
                nn.ModuleList(InvResMLP(widths[k], 2 * r, cfg.nsample) for _ in range(cfg.blocks[k] - 1))
            )
            r *= 2
        self.up = nn.ModuleList(
            FeaturePropagation(widths[k] + widths[k - 1], widths[k - 1])
            for k in range(len(widths) - 1, cfg.decode_to, -1)
        )
        self.widths = widths

    def forward(
        self, xyz: torch.Tensor, feats: torch.Tensor
    ) -> tuple[list[torch.Tensor], list[torch.Tensor]]:
        """xyz (B, N, 3) metres, feats (B, in_channels, N) -> (points per level, features per level)."""
        f = self.stem(feats)
        for block in self.stem_blocks:
            f = block(xyz, f)
        points, features = [xyz], [f]
        for down, blocks in zip(self.down, self.stages, strict=True):
            xyz, f = down(xyz, f)
            for block in cast(nn.ModuleList, blocks):
                f = block(xyz, f)
            points.append(xyz)
            features.append(f)
        for j, up in enumerate(self.up):  # deepest first; each level is overwritten in place
            k = len(features) - 1 - j
            features[k - 1] = up(points[k - 1], points[k], features[k - 1], features[k])
        return points, features
