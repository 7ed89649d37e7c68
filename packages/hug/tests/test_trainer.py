"""The trainer: the loss falls on a fixed batch, and a resumed run continues bit for bit."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
import torch

from hug_grasp.data.normalise import Normaliser
from hug_grasp.geometry.rotations import matrix_to_6d
from hug_grasp.hand.kinematics import HandKinematics
from hug_grasp.io.canonical_hand import load_canonical_hand
from hug_grasp.model.hug_model import HugModel
from hug_grasp.training.loss import flow_matching_loss, interpolate
from hug_grasp.training.trainer import TrainConfig, Trainer


def fixed_batch(b: int = 4) -> dict:
    g = torch.Generator().manual_seed(0)
    rot = torch.linalg.qr(torch.randn(b * 16, 3, 3, generator=g))[0]
    rot = rot * torch.sign(torch.linalg.det(rot))[:, None, None]
    target = torch.cat(
        [torch.randn(b, 3, generator=g) * 0.05, matrix_to_6d(rot[:b]), matrix_to_6d(rot[b:]).reshape(b, 90)],
        1,
    )
    return {
        "image": torch.randint(0, 255, (b, 3, 224, 224), dtype=torch.uint8, generator=g),
        "points": torch.rand(b, 256, 3, generator=g) * 0.2 + torch.tensor([-0.1, -0.1, 0.5]),
        "colours": torch.rand(b, 256, 3, generator=g),
        "K": torch.tensor([[200.0, 0, 111.5], [0, 200.0, 111.5], [0, 0, 1]]).expand(b, 3, 3),
        "query": torch.tensor([[0.0, 0.0, 0.6]]).expand(b, 3),
        "target": target,
    }


def make(tmp_path: Path, write_hand, tiny_config) -> Trainer:
    torch.manual_seed(0)
    tmp_path.mkdir(parents=True, exist_ok=True)
    write_hand(tmp_path / "hand.npz", kinematic=True)
    kin = HandKinematics(load_canonical_hand(tmp_path / "hand.npz"))
    batch = fixed_batch()
    norm = Normaliser.fit([{"target": t} for t in batch["target"]])
    return Trainer(
        HugModel(tiny_config()), kin, norm, TrainConfig(lr=3e-3, lr_point_encoder=3e-3, warmup=1, ema_start=2)
    )


def held_out_loss(trainer: Trainer, batch: dict) -> float:
    """The loss at fixed noise and flow times, so that it measures the model, not the draw."""
    g = torch.Generator().manual_seed(123)
    x0 = trainer.normaliser.normalise(batch["target"])
    noise, t = torch.randn(x0.shape, generator=g), torch.rand(len(x0), generator=g)
    trainer.model.eval()
    with torch.no_grad():
        v = trainer.model(batch, interpolate(x0, noise, t), t)
    return flow_matching_loss(v, x0, noise, t, trainer.kin, normaliser=trainer.normaliser).total.item()


def test_loss_falls_on_a_fixed_batch(tmp_path: Path, write_hand, tiny_config) -> None:
    trainer = make(tmp_path, write_hand, tiny_config)
    batch = fixed_batch()
    before = held_out_loss(trainer, batch)
    for _ in range(60):
        trainer.step(batch)
    assert held_out_loss(trainer, batch) < 0.85 * before  # flow matching keeps an irreducible part


def test_resume_continues_the_same_loss_curve(tmp_path: Path, write_hand, tiny_config) -> None:
    batch = fixed_batch()
    a = make(tmp_path / "a", write_hand, tiny_config)
    for _ in range(3):
        a.step(batch)
    a.save_state(tmp_path / "state")
    expected = [a.step(batch).total.item() for _ in range(3)]
    b = make(tmp_path / "b", write_hand, tiny_config)
    b.load_state(tmp_path / "state")
    assert b.step_count == 3
    assert [b.step(batch).total.item() for _ in range(3)] == expected
    assert all(torch.equal(x, y) for x, y in zip(a.ema.values(), b.ema.values(), strict=True))


def test_configs_carry_the_training_budget_they_are_meant_for() -> None:
    """``small`` (and any config built on it) trains with CPU-sized batches, and a warm-up and EMA
    that start within the run; ``default`` keeps the paper's settings. CPU-sized: 16 scenes a
    step for a model that encodes an image or a point cloud, 256 for one that reads only the
    percentile code of cached samples (its step costs the flow's, about 0.1 s)."""
    from hug_grasp.training.configs import load_config, shipped_configs

    _, paper, _ = load_config("default")
    assert (paper.batch_size, paper.warmup, paper.ema_start, paper.steps) == (128, 5000, 50_000, 100_000)
    for name in shipped_configs():
        model, train, _ = load_config(name)
        if model.image_encoder != "small":
            continue
        flow_only = train.sample_cache and model.shape_code == "percentiles"
        assert train.batch_size <= (256 if flow_only and not (model.use_points or model.use_image) else 16)
        assert train.warmup < train.steps / 10
        assert train.ema_start < train.steps / 5
    _, ablation, _ = load_config("no_3d_loss")  # based on the paper's model: the paper's budget
    assert ablation.landmark_weight == 0.0
    assert ablation.batch_size == paper.batch_size
    small_model, small, _ = load_config("small")
    for name in ("no_crop", "no_painting", "no_3d_loss", "points_only", "rgb_only"):  # --base small
        model, train, description = load_config(name, "small")
        assert model.image_encoder == small_model.image_encoder
        assert train.batch_size == small.batch_size
        assert train.steps == small.steps
        assert "(on small)" in description
    model, _, _ = load_config("no_crop", "small")
    assert model.crop_radius_m is None  # the ablation's own change survives the new base


def test_a_non_finite_loss_stops_before_the_update(tmp_path: Path, write_hand, tiny_config) -> None:
    """A NaN in a batch's target stops the step with its number and the batch's entries, and
    leaves the weights (raw and EMA) as they were: no NaN checkpoint can follow. (The forward
    pass has run, so BatchNorm's running statistics moved by one finite batch: the entries'
    inputs are checked finite when they load, ``data/samples.make_sample``.)"""
    import pytest

    from hug_grasp.errors import InputError

    trainer = make(tmp_path, write_hand, tiny_config)
    batch = fixed_batch()
    trainer.step(batch)
    before = {k: v.clone() for k, v in trainer.model.named_parameters()}
    ema = {k: v.clone() for k, v in trainer.ema.items()}
    bad = {**batch, "target": batch["target"].clone(), "key": ["rec_a/000001", "rec_a/000002", "b", "c"]}
    bad["target"][2, 0] = float("nan")
    with pytest.raises(
        InputError, match=r"step 2: the loss is nan .* rec_a/000001, rec_a/000002, b, c; .* step 1"
    ):
        trainer.step(bad)
    assert trainer.step_count == 1
    assert all(torch.equal(before[k], v) for k, v in trainer.model.named_parameters())
    assert all(torch.equal(ema[k], v) for k, v in trainer.ema.items())
    trainer.step(batch)  # a finite batch goes on from there
    assert trainer.step_count == 2


@pytest.mark.parametrize(
    ("section", "fields", "says"),
    [
        ("train", {"lr": "1e-4"}, "train.lr: expected a finite number"),
        ("train", {"lr": float("nan")}, "train.lr: expected a finite number"),
        ("train", {"steps": 1.5}, "train.steps: expected int"),
        ("model", {"painting": 1}, "model.painting: expected bool"),
        ("model", {"num_points": True}, "model.num_points: expected int"),
        ("model", {"pointnext": {"blocks": [1, "2"]}}, "model.pointnext.blocks[1]: expected int"),
        ("model", {"dropout": 0.1}, "model: unknown keys dropout"),
    ],
)
def test_a_config_field_of_the_wrong_type_is_named(tmp_path, section, fields, says) -> None:
    """Every field is read as the type of its default (an int is a float; null only where the
    field may be null), so a typo fails at load naming the field, never deep in training."""
    from hug_grasp.errors import InputError
    from hug_grasp.training.configs import load_config

    path = tmp_path / "c.json"
    path.write_text(
        json.dumps({"format": "hug.train_config", "version": 1, "base": "small", section: fields})
    )
    with pytest.raises(InputError, match=re.escape(says)):
        load_config(str(path))
    good = {
        "train": {"lr": 3, "steps": 10},
        "model": {"crop_radius_m": None, "pointnext": {"blocks": [1, 2]}},
    }
    path.write_text(json.dumps({"format": "hug.train_config", "version": 1, "base": "small", **good}))
    model, train, _ = load_config(str(path))
    assert (train.lr, train.steps, model.crop_radius_m) == (3, 10, None)
