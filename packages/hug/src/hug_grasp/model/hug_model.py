"""The HUG grasp model: scene encoder + flow transformer (the paper's model section; docs/architecture.md).

Scene (once per frame and click):
  image  -> patch features (16 x 16): frozen DINOv2-B/14-reg4, or a small encoder for CPU;
  points -> PointNeXt U-Net -> the 256 decoded tokens of its 256-point level with metric centroids;
  point painting: each centroid samples the patch features at its projection, concatenated with
  its point feature, 2-layer MLP to the fusion width, plus Fourier features of the centroid
  relative to the query point;
  fusion: a query token (Fourier features of the query) cross-attends to the 256 tokens, then a
  4-layer pre-norm transformer over [query, tokens] (with ``fusion_norm``, a final LayerNorm);
  with ``shape_points`` k > 0, the local shape code is added to the fused query token:
  code = MLP(max_i PointMLP(p_i - q)) over the k crop points p_i nearest the query q, or with
  ``shape_code`` "percentiles" code = MLP(percentiles_{5,25,50,75,95}(p_i - q) per axis / 2 cm);
  with neither points nor image ("shape only") the code is also the one scene token.
Flow (50 Euler steps, K samples in one batch): 3 group tokens (wrist translation, wrist rotation,
finger rotations) embedded from the normalised 99-d state, 6 DiT blocks conditioned on
c = t_emb + MLP(query token), cross-attending to the scene tokens, 3 output heads -> velocity.
Guidance (with ``cond_dropout`` > 0): a learned null scene, one conditioning vector and one
context token, stands in for the dropped scenes when training; sampling with guidance w follows
v = v(x, t | ∅) + w · (v(x, t | scene) − v(x, t | ∅)) (w = 1: the conditional velocity alone).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, cast

import torch
from torch import nn

from hug_grasp.data.grasp_state import GROUPS
from hug_grasp.model.config import SHAPE_PERCENTILE_SCALE_M, SHAPE_PERCENTILES, check_guidance
from hug_grasp.model.config import HugConfig as HugConfig  # re-exported: cli/info.py, training/loop.py
from hug_grasp.model.dit import DiTBlock, FinalLayer, zero_init
from hug_grasp.model.embeddings import FourierFeatures, TimestepEmbedder
from hug_grasp.model.image import Dinov2Encoder, SmallImageEncoder
from hug_grasp.model.painting import paint
from hug_grasp.model.pointnext import PointNeXt

if TYPE_CHECKING:
    from collections.abc import Iterable


class LocalShapeCode(nn.Module):
    """(B, N, 3) crop points and (B, 3) query, model frame (metres) -> (B, fusion_dim): a code of
    the ``cfg.shape_points`` points nearest the query, relative to it; ``cfg.shape_code``
    "pointnet" (a PointNet over them) or "percentiles" (an MLP of their per-axis percentiles,
    (B, 15) ordered x's five, y's, z's, over ``SHAPE_PERCENTILE_SCALE_M``)."""

    q: torch.Tensor  # the "percentiles" code's buffer

    def __init__(self, cfg: HugConfig) -> None:
        super().__init__()
        w, d = cfg.shape_width, cfg.fusion_dim
        self.k = cfg.shape_points
        self.point_mlp: nn.Module | None = None
        if cfg.shape_code == "pointnet":
            self.point_mlp = nn.Sequential(
                nn.Linear(3, w), nn.GELU(), nn.Linear(w, 2 * w), nn.GELU(), nn.Linear(2 * w, 4 * w)
            )
            code_in = 4 * w
        else:
            self.register_buffer("q", torch.tensor(SHAPE_PERCENTILES) / 100.0, persistent=False)
            code_in = 3 * len(SHAPE_PERCENTILES)
        self.out = nn.Sequential(nn.Linear(code_in, d), nn.GELU(), nn.Linear(d, d))

    def summary(self, points: torch.Tensor, query: torch.Tensor) -> torch.Tensor:
        """What ``out`` reads: (B, 4 shape_width) pooled point features, or (B, 15) percentiles
        over the scale (x's 5th ... 95th, then y's, then z's)."""
        rel = points - query[:, None]
        nearest = rel.square().sum(-1).topk(self.k, dim=1, largest=False).indices
        local = torch.gather(rel, 1, nearest[..., None].expand(-1, -1, 3))
        if self.point_mlp is not None:
            return self.point_mlp(local).amax(1)
        spread = torch.quantile(local.float(), self.q, dim=1).permute(1, 2, 0).flatten(1)
        return spread.to(local.dtype) / SHAPE_PERCENTILE_SCALE_M

    def forward(self, points: torch.Tensor, query: torch.Tensor) -> torch.Tensor:
        return self.out(self.summary(points, query))


class SceneEncoder(nn.Module):
    def __init__(self, cfg: HugConfig, dinov2_weights: str | None = None, load_dinov2: bool = True) -> None:
        super().__init__()
        self.cfg = cfg
        # Built only when something reads it (DDP wants every parameter used): the image feeds
        # the tokens through painting, or is the tokens in the "RGB only" ablation.
        self.image: nn.Module | None = None
        if cfg.runs_image_encoder:
            if cfg.image_encoder == "dinov2":
                self.image = Dinov2Encoder(dinov2_weights, load=load_dinov2)
            else:
                self.image = SmallImageEncoder(cfg.small_image_dim)
        self.points = PointNeXt(cfg.pointnext) if cfg.use_points else None
        d = cfg.fusion_dim
        self.token_mlp = self.image_tokens = None
        if cfg.use_points:
            paint_dim = self.image.dim if self.image is not None else 0
            token_in = cast(PointNeXt, self.points).widths[cfg.token_level] + paint_dim
            self.token_mlp = nn.Sequential(nn.Linear(token_in, d), nn.GELU(), nn.Linear(d, d))
        elif cfg.use_image:  # "RGB only": the patch features are the tokens
            self.image_tokens = nn.Linear(cast("Dinov2Encoder | SmallImageEncoder", self.image).dim, d)
        self.fourier = FourierFeatures(3, cfg.fourier_size, cfg.fourier_scale)
        self.pos = nn.Linear(self.fourier.out_dim, d)
        self.query_embed = nn.Sequential(nn.Linear(self.fourier.out_dim, d), nn.GELU(), nn.Linear(d, d))
        self.query_attn = nn.MultiheadAttention(d, cfg.fusion_heads, batch_first=True)
        layer = nn.TransformerEncoderLayer(
            d, cfg.fusion_heads, 4 * d, dropout=0.0, activation="gelu", batch_first=True, norm_first=True
        )
        norm = nn.LayerNorm(d) if cfg.fusion_norm else None
        self.fusion = nn.TransformerEncoder(layer, cfg.fusion_layers, norm=norm, enable_nested_tensor=False)
        self.shape = LocalShapeCode(cfg) if cfg.shape_points else None

    def forward(
        self,
        image: torch.Tensor | None,
        points: torch.Tensor,
        colours: torch.Tensor,
        K: torch.Tensor,
        query: torch.Tensor,
        *,
        R_model_camera: torch.Tensor | None = None,
    ) -> torch.Tensor:
        """Inputs in the model's frame (metres) -> (B, 1 + T, fusion_dim) tokens, the query token
        first. ``R_model_camera`` (B, 3, 3) turns camera-frame vectors into that frame (gravity
        configs); None: the camera frame itself. Painting projects in the camera frame."""
        cfg = self.cfg
        patches = self.image(image) if self.image is not None else None
        if cfg.use_points:
            rel = points - query[:, None]  # PointNeXt sees the crop centred on the query
            colours = colours if cfg.point_colours else torch.zeros_like(colours)
            levels, feats = cast(PointNeXt, self.points)(rel, torch.cat([rel, colours], -1).transpose(1, 2))
            centroids = levels[cfg.token_level] + query[:, None]
            tok = feats[cfg.token_level].transpose(1, 2)
            if patches is not None:
                seen = centroids if R_model_camera is None else centroids @ R_model_camera
                tok = torch.cat([tok, paint(patches, seen, K)], -1)
            tokens = cast(nn.Sequential, self.token_mlp)(tok) + self.pos(self.fourier(centroids))
        elif cfg.use_image:
            tokens = cast(nn.Linear, self.image_tokens)(
                cast(torch.Tensor, patches).flatten(2).transpose(1, 2)
            )
        code = self.shape(points, query)[:, None] if self.shape is not None else None
        if not (cfg.use_points or cfg.use_image):  # "shape only": the code is the one token
            tokens = code
        q = self.query_embed(self.fourier(query))[:, None]
        q = q + self.query_attn(q, tokens, tokens, need_weights=False)[0]
        fused = self.fusion(torch.cat([q, cast(torch.Tensor, tokens)], 1))
        if code is None:
            return fused
        return torch.cat([fused[:, :1] + code, fused[:, 1:]], 1)


class FlowTransformer(nn.Module):
    """Velocity of the normalised 99-d state at flow time t, given the scene tokens."""

    def __init__(self, cfg: HugConfig) -> None:
        super().__init__()
        d = cfg.flow_dim
        self.embed = nn.ModuleList(nn.Linear(g, d) for g in GROUPS)
        self.group_pos = nn.Parameter(torch.zeros(1, len(GROUPS), d))
        self.t_embed = TimestepEmbedder(d)
        self.cond = nn.Sequential(nn.Linear(cfg.fusion_dim, d), nn.SiLU(), nn.Linear(d, d))
        self.context = nn.Linear(cfg.fusion_dim, d)
        self.blocks = nn.ModuleList(DiTBlock(d, cfg.flow_heads) for _ in range(cfg.flow_blocks))
        self.final = FinalLayer(d, GROUPS)
        if cfg.guidable:  # the null scene: its conditioning vector and its one context token
            self.null_cond = nn.Parameter(torch.zeros(1, d))
            self.null_context = nn.Parameter(torch.zeros(1, 1, d))
        self._init()

    def _init(self) -> None:
        for m in self.modules():
            if isinstance(m, nn.Linear):
                nn.init.xavier_uniform_(m.weight)
                nn.init.zeros_(m.bias)
        for lin in cast("tuple[nn.Linear, nn.Linear]", (self.t_embed.mlp[0], self.t_embed.mlp[2])):
            nn.init.normal_(lin.weight, std=0.02)
        nn.init.normal_(self.group_pos, std=0.02)
        for block in cast("Iterable[DiTBlock]", self.blocks):
            zero_init(block.adaLN_modulation[-1])
            zero_init(block.cross.attn.out_proj)
        zero_init(self.final.adaLN_modulation[-1])
        for head in self.final.heads:
            zero_init(head)

    def prepare(self, scene: torch.Tensor, drop: torch.Tensor | None = None) -> tuple[torch.Tensor, list]:
        """Once per scene: the query token's conditioning and each block's cross-attention keys
        and values, shared by all samples of that scene. ``drop`` (b,) bool (training with
        ``cond_dropout``): those scenes are replaced by the null scene."""
        scene = scene.to(self.dtype)
        context, cond = self.context(scene), self.cond(scene[:, 0])
        if drop is not None:
            cond = torch.where(drop[:, None], self.null_cond.to(cond.dtype), cond)
            context = torch.where(drop[:, None, None], self.null_context.to(context.dtype), context)
        return cond, [block.cross.keys_values(context) for block in cast("Iterable[DiTBlock]", self.blocks)]

    def prepare_null(self, scenes: int) -> tuple[torch.Tensor, list]:
        """``prepare`` of the null scene for ``scenes`` scenes (guided sampling)."""
        cond = self.null_cond.to(self.dtype).expand(scenes, -1)
        context = self.null_context.to(self.dtype).expand(scenes, -1, -1)
        return cond, [block.cross.keys_values(context) for block in cast("Iterable[DiTBlock]", self.blocks)]

    @property
    def dtype(self) -> torch.dtype:
        """The weights' dtype: float32, or bfloat16 for fast sampling (``HugModel.sample``)."""
        return self.context.weight.dtype

    def forward(
        self,
        x: torch.Tensor,
        t: torch.Tensor,
        scene: torch.Tensor | None = None,
        prepared: tuple[torch.Tensor, list] | None = None,
        *,
        drop: torch.Tensor | None = None,
    ) -> torch.Tensor:
        """Velocity of x (b * S, 99) at times t, (b * S,) or one per scene (b,): S samples of each
        of b scenes, given the scene tokens (b, T, fusion_dim) or their ``prepare``d form;
        ``drop`` as in ``prepare``."""
        cond, kvs = prepared if prepared is not None else self.prepare(cast(torch.Tensor, scene), drop)
        # torch.split's stub types the sizes int | list[int]; the tuple GROUPS works as well.
        parts = torch.split(x.to(self.dtype), GROUPS, -1)  # pyright: ignore[reportArgumentType]
        h = torch.stack([emb(p) for emb, p in zip(self.embed, parts, strict=True)], 1) + self.group_pos
        # One flow time per scene (sampling) conditions once per scene; one per row (training) per row.
        c = self.t_embed(t) + (
            cond if len(t) == len(cond) else cond.repeat_interleave(len(t) // len(cond), 0)
        )
        for block, kv in zip(self.blocks, kvs, strict=True):
            h = block(h, c, kv)
        return self.final(h, c).float()


class HugModel(nn.Module):
    def __init__(
        self, cfg: HugConfig | None = None, dinov2_weights: str | None = None, load_dinov2: bool = True
    ) -> None:
        super().__init__()
        self.cfg = cfg or HugConfig()
        self.scene = SceneEncoder(self.cfg, dinov2_weights, load_dinov2)
        self.flow = FlowTransformer(self.cfg)

    def encode_scene(self, batch: dict) -> torch.Tensor:
        """The scene tokens of a batch (``data.samples``' keys; ``R_model_camera`` when present,
        ``image`` when the config reads it)."""
        return self.scene(
            batch.get("image"),
            batch["points"],
            batch["colours"],
            batch["K"],
            batch["query"],
            R_model_camera=batch.get("R_model_camera"),
        )

    def forward(
        self, batch: dict, x_t: torch.Tensor, t: torch.Tensor, *, drop: torch.Tensor | None = None
    ) -> torch.Tensor:
        """Velocity at (x_t, t), (B * S, 99) and (B * S,): S consecutive rows per scene;
        ``drop`` (B,) bool: the scenes replaced by the null scene (``cond_dropout``)."""
        scene = self.encode_scene(batch)
        return self.flow(x_t, t, scene, drop=drop)

    @torch.no_grad()
    def sample(
        self,
        batch: dict,
        samples: int = 1,
        steps: int = 50,
        generator: torch.Generator | None = None,
        *,
        guidance: float = 1.0,
    ) -> torch.Tensor:
        """(B, samples, 99) normalised states by Euler integration from noise (t = 1) to data:
        the scene is encoded once, its cross-attention keys/values computed once, and the
        ``samples`` flows run as one batch. ``guidance`` w ≠ 1 (a ``guidable`` config) follows
        v(∅) + w · (v(scene) − v(∅)); an ``InputError`` for a model without the null scene."""
        check_guidance(guidance, self.cfg)
        scene = self.encode_scene(batch)
        prepared = self.flow.prepare(scene)
        null = self.flow.prepare_null(scene.shape[0]) if guidance != 1.0 else None
        n = scene.shape[0] * samples
        # The state and the flow time stay float32 whatever the flow's weights are.
        x = torch.randn(n, sum(GROUPS), generator=generator, device=scene.device)
        for k in range(steps):
            t = torch.full((scene.shape[0],), 1.0 - k / steps, device=scene.device)
            v = self.flow(x, t, prepared=prepared)
            if null is not None:
                v_null = self.flow(x, t, prepared=null)
                v = v_null + guidance * (v - v_null)
            x = x - v / steps
        return x.reshape(scene.shape[0], samples, -1)


def parameter_counts(model: HugModel) -> dict[str, int]:
    """Parameters per module, as ``hug model-info`` prints them."""
    s = model.scene

    def count(m: nn.Module | None) -> int:
        return 0 if m is None else sum(p.numel() for p in m.parameters())

    return {
        "image encoder": count(s.image),
        "PointNeXt": count(s.points),
        "point painting + token MLP": count(s.token_mlp) + count(s.image_tokens),
        "Fourier projections + query": count(s.pos) + count(s.query_embed) + count(s.query_attn),
        "fusion transformer": count(s.fusion),
        "local shape code": count(s.shape),
        "flow transformer": count(model.flow),
    }
