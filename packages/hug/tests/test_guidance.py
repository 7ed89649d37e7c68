"""Condition dropout and classifier-free guidance (``model.cond_dropout``, ``--guidance``).

Known answers: at guidance 0 the flow is the null scene's alone, so two different scenes sampled
from the same noise give the same states; at guidance 1 a guided model samples what its
conditional flow alone gives; both engines agree at any scale; a model trained without the null
scene, a scale that is not finite or negative, and a checkpoint's malformed ``sampling.guidance``
are refused by name.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch
from click.testing import CliRunner

from hug_grasp.cli import main
from hug_grasp.data.normalise import Normaliser
from hug_grasp.errors import InputError
from hug_grasp.io.checkpoint import load_checkpoint, save_checkpoint
from hug_grasp.model.numpy_forward import NumpyHugModel
from hug_grasp.training.trainer import TrainConfig, Trainer

FRAME = Path(__file__).resolve().parents[3] / "examples" / "frame.npz"


def guided_config(tiny_config, **changes):
    return replace(tiny_config(), **{"num_points": 512, "use_points": False, "cond_dropout": 0.2, **changes})


def other_scene(inputs: dict) -> dict:
    """The same view with another image: another scene for an RGB-only model."""
    return {**inputs, "image": np.ascontiguousarray(inputs["image"][:, ::-1, ::-1])}


def torch_sample(model, inputs: dict, seed: int, guidance: float) -> np.ndarray:
    batch = {k: torch.from_numpy(v)[None] for k, v in inputs.items()}
    gen = torch.Generator().manual_seed(seed)
    return model.sample(batch, samples=5, steps=4, generator=gen, guidance=guidance)[0].numpy()


def torch_noise(seed: int) -> np.ndarray:
    """The noise ``HugModel.sample`` starts from for one scene of 5 samples."""
    return torch.randn(5, 99, generator=torch.Generator().manual_seed(seed)).numpy()


@pytest.mark.parametrize("guidance", [0.0, 1.0, 2.5])
def test_both_engines_guide_alike(tiny_config, random_model, scene_inputs, guidance: float) -> None:
    cfg = guided_config(tiny_config)
    model = random_model(cfg)
    inputs = scene_inputs(cfg.num_points)
    engine = NumpyHugModel(cfg, {k: v.numpy() for k, v in model.state_dict().items()})
    states_t = torch_sample(model, inputs, 7, guidance)
    states_n = engine.sample(inputs, torch_noise(7), 4, guidance=guidance)
    assert np.abs(states_t - torch_noise(7)).max() > 0.1  # the flow moved the noise
    assert np.abs(states_n - states_t).max() <= 1e-5 * np.abs(states_t).max()


def test_guidance_one_is_the_conditional_flow_and_zero_ignores_the_scene(
    tiny_config, random_model, scene_inputs, torch_run
) -> None:
    cfg = guided_config(tiny_config)
    model = random_model(cfg)
    inputs = scene_inputs(cfg.num_points)
    _, conditional = torch_run(model, inputs, torch_noise(3), steps=4)
    assert np.array_equal(torch_sample(model, inputs, 3, 1.0), conditional)
    a, b = torch_sample(model, inputs, 3, 0.0), torch_sample(model, other_scene(inputs), 3, 0.0)
    assert np.allclose(a, b, atol=1e-6)
    guided = torch_sample(model, inputs, 3, 3.0), torch_sample(model, other_scene(inputs), 3, 3.0)
    assert np.abs(guided[0] - guided[1]).max() > 10 * np.abs(a - b).max() + 1e-3  # the scene counts


def test_a_model_without_the_null_scene_refuses_guidance(tiny_config, random_model, scene_inputs) -> None:
    cfg = replace(tiny_config(), num_points=512, use_points=False)
    model = random_model(cfg)
    inputs = scene_inputs(cfg.num_points)
    with pytest.raises(InputError, match=r"guidance 2.0: this model was trained without condition dropout"):
        torch_sample(model, inputs, 0, 2.0)
    engine = NumpyHugModel(cfg, {k: v.numpy() for k, v in model.state_dict().items()})
    with pytest.raises(InputError, match=r"model.cond_dropout 0"):
        engine.sample(inputs, torch_noise(0), 4, guidance=2.0)
    for bad in (float("nan"), -1.0, float("inf")):
        with pytest.raises(InputError, match="expected a finite scale >= 0"):
            torch_sample(random_model(guided_config(tiny_config)), inputs, 0, bad)
    with pytest.raises(InputError, match=r"model.cond_dropout 1.0: expected a share in \[0, 1\)"):
        guided_config(tiny_config, cond_dropout=1.0)


def test_training_drops_scenes_for_the_null_scene(tiny_config, random_model, scene_inputs) -> None:
    cfg = guided_config(tiny_config, cond_dropout=0.9)
    model = random_model(cfg)
    inputs = scene_inputs(cfg.num_points)
    batch = {k: torch.from_numpy(np.stack([v, v])) for k, v in inputs.items()}
    batch["target"] = torch.randn(2, 99)
    # A dropped scene is the null scene whatever the inputs: the velocity ignores them.
    x, t = torch.randn(2, 99), torch.rand(2)
    drop = torch.tensor([True, True])
    with torch.no_grad():
        v = model(batch, x, t, drop=drop)
        other = {**batch, "image": torch.flip(batch["image"], (-1, -2))}
        assert torch.allclose(model(other, x, t, drop=drop), v, atol=1e-6)
        assert not torch.allclose(model(other, x, t), model(batch, x, t), atol=1e-3)
    before = model.flow.null_cond.detach().clone()
    trainer = Trainer(model, None, Normaliser(torch.zeros(99), torch.ones(99)), TrainConfig.small())
    trainer.step(batch)
    assert not torch.equal(model.flow.null_cond, before)  # the null scene learns


def test_the_checkpoint_holds_the_guidance_to_sample_with(tiny_config, random_model, tmp_path: Path) -> None:
    norm = Normaliser(torch.zeros(99), torch.ones(99))
    guided, plain = guided_config(tiny_config), replace(guided_config(tiny_config), cond_dropout=0.0)
    for name, cfg in (("guided", guided), ("plain", plain)):
        save_checkpoint(tmp_path / name, random_model(cfg).state_dict(), cfg, norm, "abc", side="right")
    assert load_checkpoint(tmp_path / "guided").sampling_guidance() == 1.0  # as written
    assert load_checkpoint(tmp_path / "guided").sampling_guidance(2.0) == 2.0
    config = tmp_path / "guided" / "config.json"
    for value, expected in ((2.5, None), ("2", "expected a number"), (-3, "expected a finite scale")):
        doc = json.loads(config.read_text())
        doc["sampling"]["guidance"] = value
        config.write_text(json.dumps(doc))
        if expected is None:
            assert load_checkpoint(tmp_path / "guided").sampling_guidance() == 2.5
        else:
            with pytest.raises(InputError, match=f"{config}: sampling.guidance.*{expected}"):
                load_checkpoint(tmp_path / "guided").sampling_guidance()
    with pytest.raises(InputError, match="trained without condition dropout"):
        load_checkpoint(tmp_path / "plain").sampling_guidance(2.0)


def test_the_cli_names_the_flag() -> None:
    argv = ["predict", "--rgbd", str(FRAME), "--click", "112,98", "--guidance", "2"]
    result = CliRunner().invoke(main, argv)  # the shipped model has no null scene
    assert result.exit_code == 2, result.output
    assert result.output.startswith("error: --guidance 2.0: this model was trained without condition dropout")
    assert len(result.output.strip().splitlines()) == 1
    heuristic = [*argv[:5], "--method", "heuristic", "--mano", str(FRAME), "--guidance", "2"]
    result = CliRunner().invoke(main, heuristic)
    assert result.exit_code == 2
    assert "--guidance: scales the model's flow" in result.output
