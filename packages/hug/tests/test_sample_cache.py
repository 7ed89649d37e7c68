"""The percentile shape code and the training-sample cache (``train.sample_cache``): the code
reads the per-axis percentiles of the points nearest the query, and the cache serves each
entry's sample once per epoch, in an order fixed by the seed and the epoch."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch

from hug_grasp.data.dataset import open_datasets
from hug_grasp.data.samples import SampleParams
from hug_grasp.data.stream import GraspStream, StreamParams
from hug_grasp.errors import InputError
from hug_grasp.model.config import SHAPE_PERCENTILE_SCALE_M
from hug_grasp.model.hug_model import LocalShapeCode
from hug_grasp.training.loop import SampleCache
from hug_grasp.training.trainer import TrainConfig

PERCENTILE_ONLY = {
    "use_points": False,
    "use_image": False,
    "shape_points": 64,
    "shape_code": "percentiles",
    "num_points": 256,
}


def test_the_percentile_code_reads_the_percentiles_of_the_nearest_points(tiny_config) -> None:
    code = LocalShapeCode(replace(tiny_config(), **PERCENTILE_ONLY))
    rng = np.random.default_rng(0)
    near = rng.uniform(-0.03, 0.03, (64, 3))  # the 64 points nearest the query (within 5.2 cm)
    far = rng.uniform(0.2, 0.3, (192, 3)) * rng.choice([-1, 1], (192, 3))  # none nearer than 34 cm
    query = np.array([0.1, -0.2, 0.6])
    points = rng.permutation(np.concatenate([near, far])) + query
    got = code.summary(torch.tensor(points[None]), torch.tensor(query[None]))[0].numpy()
    expected = [np.percentile(near[:, axis], p) for axis in range(3) for p in (5, 25, 50, 75, 95)]
    assert np.allclose(got * SHAPE_PERCENTILE_SCALE_M, expected, atol=1e-9)
    # the far points do not enter: moving them changes nothing
    moved = np.where(np.isin(points, near + query).all(1, keepdims=True), points, points * 1.5)
    again = code.summary(torch.tensor(moved[None]), torch.tensor(query[None]))[0].numpy()
    assert np.array_equal(again, got)


def test_a_percentile_model_trains_without_an_image(tiny_config, random_model) -> None:
    """What the cache keeps for a model that reads no image is enough for its forward pass, and
    the gradient reaches the code (random weights: AdaLN-Zero would block it at the start)."""
    model = random_model(replace(tiny_config(), **PERCENTILE_ONLY))
    rng = np.random.default_rng(1)
    batch = {
        "points": torch.tensor(rng.normal(0, 0.05, (2, 256, 3)), dtype=torch.float32),
        "colours": torch.zeros(2, 256, 3),
        "query": torch.zeros(2, 3),
        "K": torch.eye(3).expand(2, 3, 3),
    }
    v = model(batch, torch.randn(2, 99), torch.rand(2))
    assert v.shape == (2, 99)
    v.square().sum().backward()
    assert model.scene.shape.out[0].weight.grad.abs().sum() > 0


@pytest.fixture(name="cache_data")
def cache_data_fixture(tmp_path: Path, write_dataset):
    root = write_dataset(tmp_path / "ds", [0.0, 0.01, 0.02, 0.03, 0.04])
    params = StreamParams(SampleParams(n_points=256, query="click"), seed=3)
    return open_datasets([root]), params


def test_the_cache_serves_each_entry_once_per_epoch_in_a_seeded_order(cache_data) -> None:
    datasets, params = cache_data
    cache = SampleCache(datasets, params, 0, 1, workers=0, drop=("image",))
    streamed = {s["key"]: s for s in GraspStream(datasets, replace(params, shuffle_buffer=0))}
    assert sorted(s["key"] for s in cache.samples) == sorted(streamed)
    for sample in cache.samples:
        assert "image" not in sample
        assert np.array_equal(sample["target"], streamed[sample["key"]]["target"])
        assert np.array_equal(sample["query"], streamed[sample["key"]]["query"])
    epochs = cache.epochs(2, seed=3, rank=0)
    first = [next(epochs)["key"] for _ in range(4)]  # two batches of 2 per epoch (one left over)
    one, two = first[0] + first[1], first[2] + first[3]
    assert len(set(one)) == len(set(two)) == 4
    assert one != two  # another permutation in the next epoch
    assert next(epochs)["target"].shape == (2, 99)
    # the same seed gives the same batches (a resumed run skips what it has seen)
    again = SampleCache(datasets, params, 0, 1, workers=0, drop=("image",)).epochs(2, seed=3, rank=0)
    assert [next(again)["key"] for _ in range(4)] == first


def test_the_cache_needs_a_full_batch_and_fixed_samples(cache_data) -> None:
    datasets, params = cache_data
    cache = SampleCache(datasets, params, 0, 1, workers=0)
    with pytest.raises(InputError, match="got no full batch of 6"):
        next(cache.epochs(6, seed=0, rank=0))
    for change in ({"query": "mask"}, {"query": "click", "augment_roll_deg": 10.0}):
        with pytest.raises(InputError, match=r"train\.sample_cache: expected train\.query click"):
            TrainConfig(sample_cache=True, **change)
