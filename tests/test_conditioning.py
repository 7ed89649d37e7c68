"""examples/value_chain/conditioning.py: the two spreads that tell a model reading its inputs
from one that ignores them, on known answers."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _module():
    spec = importlib.util.spec_from_file_location(
        "conditioning", ROOT / "examples/value_chain/conditioning.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_an_unconditional_model_has_no_spread_across_clicks() -> None:
    rng = np.random.default_rng(0)
    per_noise = rng.normal(0, 0.05, (1, 8, 3))  # the same grasps, whatever the click
    wrists = np.repeat(per_noise, 20, axis=0)
    approach = np.tile([0.0, 0.0, 1.0], (20, 8, 1))
    s = _module().spreads(wrists, approach)
    assert s["wrist_cm"]["across_clicks"] < 1e-9
    assert s["wrist_cm"]["across_noise"] > 5
    assert s["approach_deg"]["across_clicks"] < 1e-6


def test_a_deterministic_model_has_no_spread_across_noise() -> None:
    per_click = np.random.default_rng(1).normal(0, 0.05, (20, 1, 3))  # one grasp per click
    wrists = np.repeat(per_click, 8, axis=1)
    turned = np.stack([np.cos(np.linspace(0, 1, 20)), np.sin(np.linspace(0, 1, 20)), np.zeros(20)], 1)
    approach = np.repeat(turned[:, None], 8, axis=1)
    s = _module().spreads(wrists, approach)
    assert s["wrist_cm"]["across_noise"] < 1e-9
    assert s["wrist_cm"]["across_clicks"] > 5
    # the directions span 1 rad: their mean angle to the mean direction is about a quarter of it
    assert 10 < s["approach_deg"]["across_clicks"] < 20
    assert s["approach_deg"]["across_noise"] < 1e-6
