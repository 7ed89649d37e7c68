"""The model's configuration, without torch: what a checkpoint's ``model`` section holds
(docs/formats.md §10), read by the torch model (``hug_model.py``) and by the NumPy forward pass
(``numpy_forward.py``) alike."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields

from hug_grasp.data.samples import FRAMES, SampleParams
from hug_grasp.errors import InputError

SHAPE_CODES = ("pointnet", "percentiles")
SHAPE_PERCENTILES = (5.0, 25.0, 50.0, 75.0, 95.0)
SHAPE_PERCENTILE_SCALE_M = 0.02  # the percentiles' typical spread over objects (about 1-2 cm)


@dataclass(frozen=True)
class PointNeXtConfig:
    in_channels: int = 6  # xyz + rgb
    width: int = 64
    blocks: tuple[int, ...] = (1, 2, 3, 2, 2)
    strides: tuple[int, ...] = (1, 4, 4, 4, 4)
    radius: float = 0.025  # the first set abstraction's; doubles per stage
    nsample: int = 32
    decode_to: int = 0  # the finest level the decoder reaches (0: all the way to the input points)


@dataclass(frozen=True)
class HugConfig:
    """The default is the paper's model; ``HugConfig.small()`` is a CPU-sized variant."""

    image_encoder: str = "dinov2"  # or "small"
    crop_radius_m: float | None = 0.3  # ball around the query point; None: the whole view (ablation)
    num_points: int = 4096  # sampled from the crop
    small_image_dim: int = 128
    # The decoder stops at the token level: the finer levels' features would go unused.
    pointnext: PointNeXtConfig = field(default_factory=lambda: PointNeXtConfig(decode_to=2))
    token_level: int = 2  # PointNeXt level whose points become the scene tokens (256 of 4096)
    painting: bool = True
    fourier_scale: float = 1.0
    fourier_size: int = 256
    fusion_dim: int = 1024
    fusion_layers: int = 4
    fusion_heads: int = 8
    flow_dim: int = 512
    flow_blocks: int = 6
    flow_heads: int = 8
    use_points: bool = True  # ablation "RGB only": False
    use_image: bool = True  # ablation "point cloud only": False
    point_colours: bool = True  # "point cloud only" also drops the points' RGB
    frame: str = "camera"  # or "gravity": points, query and grasp in the view's gravity frame
    # A LayerNorm after the pre-norm fusion stack (as ViT and DiT end theirs): without it the
    # query token that conditions the flow grows to ~30x the time embedding's norm, nearly the
    # same for every scene. Configs written before the field existed have none.
    fusion_norm: bool = False
    # Condition dropout (Ho & Salimans 2022, classifier-free guidance): this share of the training
    # scenes is replaced by a learned null scene, so that the flow also learns the unconditional
    # velocity and sampling can guide with it (``HugModel.sample(guidance=w)``). 0: no null scene.
    cond_dropout: float = 0.0
    # The local shape code (Qi et al. 2017, PointNet): the ``shape_points`` crop points nearest
    # the query, relative to it in the model's frame, through a shared per-point MLP (3 ->
    # shape_width -> 2 shape_width -> 4 shape_width), max-pooled and projected to the fusion
    # width, added to the fused query token. A max of linear maps of the points is their extent
    # along learned directions, so the flow's conditioning reads the object's size and the
    # click's place on it without going through the token stack. 0: no shape code.
    shape_points: int = 0
    shape_width: int = 64
    # What the shape code computes from those k points: "pointnet" (above) or "percentiles",
    # the 5th, 25th, 50th, 75th and 95th percentiles of their x, y and z (15 numbers, divided by
    # SHAPE_PERCENTILE_SCALE_M) through an MLP (15 -> fusion_dim -> fusion_dim): a fixed
    # summary of the neighbourhood's extent that needs no point MLP, so it trains at the flow's
    # speed (docs/results.md, "A network on the lookup's descriptor").
    shape_code: str = "pointnet"

    def __post_init__(self) -> None:
        if self.frame not in FRAMES:
            raise InputError(f"model.frame {self.frame!r}: expected one of {', '.join(FRAMES)}")
        if not 0.0 <= self.cond_dropout < 1.0:
            raise InputError(f"model.cond_dropout {self.cond_dropout!r}: expected a share in [0, 1)")
        if not (isinstance(self.shape_points, int) and 0 <= self.shape_points <= self.num_points):
            raise InputError(
                f"model.shape_points {self.shape_points!r}: expected a count from 0 (none) "
                f"to num_points ({self.num_points})"
            )
        if self.shape_code not in SHAPE_CODES:
            raise InputError(
                f"model.shape_code {self.shape_code!r}: expected one of {', '.join(SHAPE_CODES)}"
            )
        if not (self.use_points or self.use_image or self.shape_points):
            raise InputError(
                "model: no scene input (use_points and use_image false, shape_points 0); "
                "expected at least one"
            )

    @property
    def guidable(self) -> bool:
        """Whether the model has the null scene that guidance ≠ 1 samples with."""
        return self.cond_dropout > 0

    @classmethod
    def small(cls) -> HugConfig:
        return cls(
            image_encoder="small",
            pointnext=PointNeXtConfig(width=16, decode_to=2),
            fusion_dim=128,
            fusion_layers=2,
            fusion_heads=4,
            flow_dim=128,
            flow_blocks=2,
            flow_heads=4,
            fourier_size=64,
        )

    @property
    def runs_image_encoder(self) -> bool:
        """Whether the image encoder feeds the tokens: through point painting, or as the tokens
        themselves in the "RGB only" ablation."""
        return self.use_image and (self.painting or not self.use_points)

    def sample_params(self) -> SampleParams:
        """The inputs the model takes at prediction: its crop radius and point count, the query
        at the click."""
        return SampleParams(
            n_points=self.num_points, radius_m=self.crop_radius_m, random_query=False, frame=self.frame
        )

    def to_json(self) -> dict:
        return asdict(self)

    @classmethod
    def from_json(cls, doc: dict) -> HugConfig:
        """The config a checkpoint's ``model`` object holds. Unknown keys are refused, not
        ignored (each field changes what the weights compute): an ``InputError`` naming them."""
        known = {f.name for f in fields(cls)}
        known_pn = {f.name for f in fields(PointNeXtConfig)}
        pn = doc.get("pointnext", {})
        unknown = sorted(set(doc) - known) + [f"pointnext.{k}" for k in sorted(set(pn) - known_pn)]
        if unknown:
            raise InputError(
                f"model: unknown keys {', '.join(unknown)} (from a newer hug, or not a hug model config)"
            )
        pn = doc["pointnext"]
        pointnext = PointNeXtConfig(**{**pn, "blocks": tuple(pn["blocks"]), "strides": tuple(pn["strides"])})
        return cls(**{**doc, "pointnext": pointnext})


def check_guidance(guidance: float, cfg: HugConfig) -> None:
    """Raises ``InputError`` for a guidance scale that is not finite and ≥ 0, or ≠ 1 for a model
    trained without condition dropout (it has no null scene to guide with)."""
    if not (math.isfinite(guidance) and guidance >= 0):
        raise InputError(f"guidance {guidance!r}: expected a finite scale >= 0 (1: no guidance)")
    if guidance != 1.0 and not cfg.guidable:
        raise InputError(
            f"guidance {guidance}: this model was trained without condition dropout "
            "(model.cond_dropout 0), so it has no unconditional velocity to guide with; use 1"
        )
