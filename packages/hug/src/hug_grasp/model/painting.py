"""Point painting: image patch features sampled at the projections of 3-D points.

Points (camera frame, metres) are projected with the K of the 224 x 224 image; pixel (u, v),
with (0, 0) the centre of the top-left pixel, maps to grid_sample's normalised coordinate
2 (u + 0.5) / 224 − 1 with ``align_corners=False``, so the image's outer edges are ±1 on the
patch-feature grid too. Points behind the camera or outside the image get zeros.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F


def paint(
    patch_features: torch.Tensor, points: torch.Tensor, K: torch.Tensor, image_size: int = 224
) -> torch.Tensor:
    """(B, C, h, w) features, (B, M, 3) points, (B, 3, 3) K -> (B, M, C) bilinear samples."""
    z = points[..., 2:].clamp_min(1e-6)
    uv = (points[..., :2] / z) @ K[:, :2, :2].transpose(1, 2) + K[:, None, :2, 2]
    grid = 2 * (uv + 0.5) / image_size - 1
    sampled = F.grid_sample(patch_features, grid[:, :, None], mode="bilinear", align_corners=False)
    visible = (points[..., 2] > 1e-6) & (grid.abs() <= 1).all(-1)
    return sampled[..., 0].transpose(1, 2) * visible[..., None]
