"""The HUG model's parts: AdaLN-Zero initialisation, parameter counts, painting, sampling, and
loading an official-layout DINOv2 checkpoint."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from hug_grasp.errors import InputError
from hug_grasp.model.dit import DiTBlock
from hug_grasp.model.hug_model import FlowTransformer, HugConfig, HugModel, parameter_counts
from hug_grasp.model.painting import paint


def batch(b: int = 2) -> dict:
    g = torch.Generator().manual_seed(0)
    K = torch.tensor([[200.0, 0, 111.5], [0, 200.0, 111.5], [0, 0, 1]]).expand(b, 3, 3)
    return {
        "image": torch.randint(0, 255, (b, 3, 224, 224), dtype=torch.uint8, generator=g),
        "points": torch.rand(b, 1024, 3, generator=g) * 0.3 + torch.tensor([-0.15, -0.15, 0.5]),
        "colours": torch.rand(b, 1024, 3, generator=g),
        "K": K,
        "query": torch.tensor([[0.0, 0.0, 0.6]]).expand(b, 3),
    }


def test_adaln_zero_starts_at_identity_and_zero_velocity() -> None:
    cfg = HugConfig.small()
    flow = FlowTransformer(cfg)
    scene = torch.randn(2, 5, cfg.fusion_dim)
    assert flow(torch.randn(2, 99), torch.rand(2), scene).abs().max() == 0
    block = flow.blocks[0]
    h = torch.randn(2, 3, cfg.flow_dim)
    kv = block.cross.keys_values(torch.randn(2, 5, cfg.flow_dim))
    assert torch.equal(block(h, torch.randn(2, cfg.flow_dim), kv), h)


def test_shared_scene_keys_equal_per_sample_attention() -> None:
    """S samples reading one scene's keys/values = nn.MultiheadAttention on repeated scenes."""
    torch.manual_seed(0)
    block = DiTBlock(64, 4)
    for p in block.parameters():
        torch.nn.init.normal_(p, std=0.2)  # away from the zero initialisation
    x, context = torch.randn(2 * 3, 3, 64), torch.randn(2, 7, 64)
    shared = block.cross(x, block.cross.keys_values(context))
    repeated = context.repeat_interleave(3, 0)
    reference = block.cross.attn(x, repeated, repeated, need_weights=False)[0]
    assert torch.allclose(shared, reference, atol=1e-5)


def test_parameter_counts() -> None:
    assert sum(p.numel() for p in DiTBlock(512, 8).parameters()) == 5_776_896  # DiT block + cross-attention
    counts = parameter_counts(HugModel(HugConfig(), load_dinov2=False))
    # PointNeXt-B at width 64, decoded to the 256-point token level (the two finer stages unused).
    assert counts["PointNeXt"] == 15_259_072 - 66_048 - 16_640
    assert counts["image encoder"] == 85_727_232
    assert abs(counts["flow transformer"] - 37_682_374) / 37_682_374 < 0.02  # the paper's figure


def test_painting_samples_the_patch_under_each_point() -> None:
    grid = torch.arange(16.0)
    features = torch.stack([grid.expand(16, 16), grid[:, None].expand(16, 16)])[
        None
    ]  # (1, 2, 16, 16): col, row
    K = torch.tensor([[[100.0, 0, 111.5], [0, 100.0, 111.5], [0, 0, 1]]])
    # Pixel centres of patches (col 3, row 10) and (12, 0): u = 14 k + 6.5.
    uv = torch.tensor([[3 * 14 + 6.5, 10 * 14 + 6.5], [12 * 14 + 6.5, 6.5]])
    z = 0.8
    points = torch.cat([(uv - 111.5) / 100.0 * z, torch.full((2, 1), z)], -1)[None]
    out = paint(features, points, K)
    assert torch.allclose(out[0], torch.tensor([[3.0, 10.0], [12.0, 0.0]]), atol=1e-5)
    behind = paint(features, -points, K)
    assert behind.abs().max() == 0


def test_sampling_encodes_the_scene_once() -> None:
    model = HugModel(HugConfig.small()).eval()
    calls = []
    model.scene.register_forward_hook(lambda *a: calls.append(1))
    x = model.sample(batch(2), samples=3, steps=4, generator=torch.Generator().manual_seed(0))
    assert x.shape == (2, 3, 99)
    assert len(calls) == 1
    assert torch.isfinite(x).all()
    again = model.sample(batch(2), samples=3, steps=4, generator=torch.Generator().manual_seed(0))
    assert torch.equal(x, again)


def official_dinov2_state(seed: int = 0, side: int = 37) -> dict[str, torch.Tensor]:
    """Random weights in the official ``dinov2_vitb14_reg4_pretrain.pth`` key layout."""
    from hug_grasp.model.vit import Dinov2ViT

    g = torch.Generator().manual_seed(seed)
    official = {}
    for name, value in Dinov2ViT().state_dict().items():  # ours -> the official repository's layout
        official[{"reg_token": "register_tokens"}.get(name, name)] = 0.02 * torch.randn(
            value.shape, generator=g
        )
    official["pos_embed"] = torch.randn(1, 1 + side * side, 768, generator=g)  # class + patch grid
    official["mask_token"] = torch.zeros(1, 768)
    return official


def test_official_dinov2_checkpoint_converts_and_loads(tmp_path: Path) -> None:
    from hug_grasp.model.image import Dinov2Encoder
    from hug_grasp.model.vit import resample_positions

    official = official_dinov2_state()
    path = tmp_path / "dinov2_vitb14_reg4_pretrain.pth"
    torch.save(official, path)
    enc = Dinov2Encoder(path)
    state = enc.vit.state_dict()
    assert torch.equal(state["patch_embed.proj.weight"], official["patch_embed.proj.weight"])
    assert torch.equal(state["reg_token"], official["register_tokens"])
    assert torch.allclose(state["cls_token"], official["cls_token"] + official["pos_embed"][:, :1])
    assert state["pos_embed"].shape == (1, 256, 768)  # resampled from 37 x 37 to 16 x 16
    # Resampling a smooth grid keeps it: a linear ramp over the image stays that ramp.
    ramp = torch.linspace(-1, 1, 37)[None, :, None, None].expand(1, 37, 37, 768).reshape(1, 37 * 37, 768)
    centres = (torch.arange(16) + 0.5) * 37 / 16 - 0.5  # output pixel centres on the input grid
    got = resample_positions(ramp, 16).reshape(16, 16, 768)[:, 0, 0]
    assert torch.allclose(got[2:-2], (-1 + 2 * centres / 36)[2:-2], atol=1e-3)
    assert not any(p.requires_grad for p in enc.vit.parameters())
    out = enc(torch.randint(0, 255, (1, 3, 224, 224), dtype=torch.uint8))
    assert out.shape == (1, 768, 16, 16)
    with pytest.raises(InputError, match="DINOv2-B/14-reg4 weights"):
        Dinov2Encoder(tmp_path / "missing.pth")


def test_dinov2_weights_that_are_not_refused(tmp_path: Path) -> None:
    """A pickle with code, a truncated file and another model's weights: one-line refusals."""
    from hug_grasp.model.image import Dinov2Encoder

    class Payload:
        def __reduce__(self):
            return (print, ("ran",))

    torch.save({"x": Payload()}, tmp_path / "evil.pth")
    with pytest.raises(InputError, match="refused") as refused:
        Dinov2Encoder(tmp_path / "evil.pth")
    assert "weights_only" not in str(refused.value)
    torch.save(official_dinov2_state(), tmp_path / "good.pth")
    (tmp_path / "cut.pth").write_bytes((tmp_path / "good.pth").read_bytes()[:5000])
    with pytest.raises(InputError, match=r"cut\.pth: not a readable"):
        Dinov2Encoder(tmp_path / "cut.pth")
    torch.save({"conv.weight": torch.zeros(3)}, tmp_path / "other.pth")
    with pytest.raises(InputError, match=r"other\.pth: not DINOv2-B/14-reg4 weights"):
        Dinov2Encoder(tmp_path / "other.pth")


def test_dinov2_matches_timm(tmp_path: Path) -> None:
    """Our ViT against timm's vit_base_patch14_reg4_dinov2 loaded through timm's own converter,
    on the same official-layout weights (16 x 16 grid, so no resampling is involved)."""
    try:
        import timm
        from timm.models.vision_transformer import checkpoint_filter_fn
    except Exception as exc:  # absent, or its torchvision does not match this torch
        pytest.skip(f"timm unavailable: {type(exc).__name__}")
    from hug_grasp.model.image import Dinov2Encoder

    official = official_dinov2_state(side=16)
    torch.save(official, tmp_path / "w.pth")
    ours = Dinov2Encoder(tmp_path / "w.pth")
    ref = timm.create_model("vit_base_patch14_reg4_dinov2", pretrained=False, img_size=224, num_classes=0)
    ref.load_state_dict(checkpoint_filter_fn(dict(official), ref))
    x = torch.rand(2, 3, 224, 224, generator=torch.Generator().manual_seed(1))
    with torch.no_grad():
        expected = ref.forward_features(ours.normalise(x))[:, ref.num_prefix_tokens :]
    got = ours(x).flatten(2).transpose(1, 2)
    assert torch.allclose(got, expected, atol=1e-4)


def test_bf16_flow_samples_like_float32() -> None:
    """``--precision bf16`` casts only the flow transformer; the state and time stay float32, so
    the sampled states match float32 sampling to bf16's resolution."""
    torch.manual_seed(0)
    model = HugModel(HugConfig.small()).eval()
    for p in model.flow.parameters():
        torch.nn.init.normal_(p, std=0.05)  # a non-trivial velocity field
    reference = model.sample(batch(1), samples=4, steps=10, generator=torch.Generator().manual_seed(0))
    model.flow.to(torch.bfloat16)
    fast = model.sample(batch(1), samples=4, steps=10, generator=torch.Generator().manual_seed(0))
    assert fast.dtype == torch.float32
    assert (fast - reference).norm() / reference.norm() < 0.02
