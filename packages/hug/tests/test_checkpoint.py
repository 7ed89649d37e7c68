"""Checkpoints: bit-exact round trip, the model rebuilt from its config, refusals."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
import torch

from hug_grasp.data.normalise import Normaliser
from hug_grasp.errors import InputError
from hug_grasp.io.checkpoint import load_checkpoint, save_checkpoint
from hug_grasp.model.hug_model import FlowTransformer, HugConfig


def test_round_trip_is_bit_exact(tmp_path: Path) -> None:
    cfg = HugConfig.small()
    torch.manual_seed(0)
    flow = FlowTransformer(cfg)
    for p in flow.parameters():  # non-trivial weights (AdaLN-Zero starts at zeros)
        p.data.normal_()
    norm = Normaliser(torch.randn(99), torch.rand(99) + 0.1)
    save_checkpoint(tmp_path / "ckpt", flow.state_dict(), cfg, norm, "abc123", side="right", step=7)
    ckpt = load_checkpoint(tmp_path / "ckpt", hand_checksum="abc123")
    assert ckpt.config == cfg
    assert ckpt.doc["step"] == 7
    assert all(torch.equal(torch.from_numpy(ckpt.weights[k]), v) for k, v in flow.state_dict().items())
    assert torch.equal(torch.from_numpy(ckpt.state_mean), norm.mean)
    assert torch.equal(torch.from_numpy(ckpt.state_std), norm.std)
    again = FlowTransformer(ckpt.config)
    again.load_state_dict({k: torch.from_numpy(v) for k, v in ckpt.weights.items()})
    x, t, scene = torch.randn(2, 99), torch.rand(2), torch.randn(2, 4, cfg.fusion_dim)
    assert torch.equal(again(x, t, scene), flow(x, t, scene))
    # Saving again replaces the folder atomically; no temporary folders are left behind.
    save_checkpoint(tmp_path / "ckpt", flow.state_dict(), cfg, norm, "abc123", side="right", step=8)
    assert load_checkpoint(tmp_path / "ckpt").doc["step"] == 8
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ckpt"]


def test_checkpoint_files_follow_the_umask(tmp_path: Path) -> None:
    """Every file of a checkpoint folder is readable as the user's umask says (the safetensors
    library alone writes its files 0600, unreadable to a group that shares the runs)."""
    cfg = HugConfig.small()
    norm = Normaliser(torch.zeros(99), torch.ones(99))
    old = os.umask(0o022)
    try:
        save_checkpoint(tmp_path / "ckpt", FlowTransformer(cfg).state_dict(), cfg, norm, "abc", side="right")
    finally:
        os.umask(old)
    modes = {p.name: p.stat().st_mode & 0o777 for p in (tmp_path / "ckpt").iterdir()}
    assert "model.safetensors" in modes
    assert set(modes.values()) == {0o644}, modes


def test_refusals(tmp_path: Path) -> None:
    cfg = HugConfig.small()
    flow = FlowTransformer(cfg)
    norm = Normaliser(torch.zeros(99), torch.ones(99))
    save_checkpoint(tmp_path / "ckpt", flow.state_dict(), cfg, norm, "abc123", side="right")
    with pytest.raises(InputError, match="trained for hand abc123"):
        load_checkpoint(tmp_path / "ckpt", hand_checksum="other")
    torch.save(flow.state_dict(), tmp_path / "ckpt" / "model.safetensors")  # a pickled torch file
    with pytest.raises(InputError, match="missing or changed"):
        load_checkpoint(tmp_path / "ckpt")
    with pytest.raises(InputError, match="expected a hug checkpoint folder"):
        load_checkpoint(tmp_path / "nothing")
