"""PointNeXt in pure torch: the sampling and grouping kernels' semantics, the parameter count
of PointNeXt-B at width 64, and the U-Net's levels."""

from __future__ import annotations

import torch

from hug_grasp.model.pointnext import PointNeXt, PointNeXtConfig, ball_query, farthest_point_sample


def test_farthest_point_sample_matches_the_greedy_definition() -> None:
    g = torch.Generator().manual_seed(0)
    xyz = torch.rand(2, 200, 3, generator=g)
    ours = farthest_point_sample(xyz, 20)
    for b in range(2):
        chosen = [0]
        d = ((xyz[b] - xyz[b, 0]) ** 2).sum(-1)
        for _ in range(19):
            nxt = int(d.argmax())
            chosen.append(nxt)
            d = torch.minimum(d, ((xyz[b] - xyz[b, nxt]) ** 2).sum(-1))
        assert ours[b].tolist() == chosen


def test_ball_query_keeps_the_first_points_in_index_order() -> None:
    support = torch.tensor([[[0.0, 0, 0], [5, 0, 0], [0.1, 0, 0], [0.2, 0, 0], [0.05, 0, 0]]])
    centers = torch.tensor([[[0.0, 0, 0], [5.0, 0, 0]]])
    idx = ball_query(support, centers, radius=0.15, k=3)
    assert idx[0, 0].tolist() == [0, 2, 4]  # index order, not distance order; 3 (0.2 m) is outside
    assert idx[0, 1].tolist() == [1, 1, 1]  # fewer than k: padded with the first found


def test_pointnext_b_width_64_parameter_count() -> None:
    model = PointNeXt(PointNeXtConfig())
    encoder = sum(
        p.numel() for m in (model.stem, model.stem_blocks, model.down, model.stages) for p in m.parameters()
    )
    decoder = sum(p.numel() for p in model.up.parameters())
    assert (encoder, decoder) == (13_862_592, 1_396_480)  # openpoints' layout, 15,259,072 in all


def test_levels_shapes_and_metric_centroids() -> None:
    g = torch.Generator().manual_seed(1)
    model = PointNeXt(PointNeXtConfig(width=16)).eval()
    xyz = torch.rand(2, 1024, 3, generator=g) * 0.6 - 0.3
    feats = torch.rand(2, 6, 1024, generator=g, requires_grad=True)
    points, features = model(xyz, feats)
    assert [p.shape[1] for p in points] == [1024, 256, 64, 16, 4]
    assert [f.shape[1] for f in features] == [16, 32, 64, 128, 256]
    # Centroids are input points (metric), picked by FPS.
    exact = (points[2][:, :, None] - xyz[:, None]).abs().sum(-1).amin(-1)
    assert exact.max() == 0
    features[2].sum().backward()
    assert feats.grad.abs().sum() > 0
