"""One optimisation step at a time, with the paper's settings (the paper's training section) as defaults.

AdamW (learning rate 1e-4, the point encoder 4e-4, weight decay 1e-3), linear warm-up, gradient
clipping at 1.0, an exponential moving average of the weights from step ``ema_start``, bf16
autocast where the device supports it. Flow time and noise come from the trainer's own seeded
generator, and its whole state (model, EMA, optimiser, scheduler, generator, step) round-trips
through safetensors, so a resumed run continues the same loss curve.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import torch
from torch import nn

from hug_grasp.data.normalise import Normaliser
from hug_grasp.data.samples import QUERIES
from hug_grasp.errors import InputError
from hug_grasp.hand.kinematics import HandKinematics
from hug_grasp.io.checkpoint import load_trainer_state, save_trainer_state
from hug_grasp.model.hug_model import HugModel
from hug_grasp.training.loss import LossParts, flow_matching_loss, interpolate


@dataclass(frozen=True)
class TrainConfig:
    steps: int = 100_000
    batch_size: int = 128
    lr: float = 1e-4
    lr_point_encoder: float = 4e-4
    weight_decay: float = 1e-3
    clip: float = 1.0
    warmup: int = 5000
    ema_decay: float = 0.9999
    ema_start: int = 50_000
    landmark_weight: float = 20.0
    # How the velocity MSE weighs the state (training/loss.py): "uniform" over its 99 numbers
    # (the paper's) or "groups" (wrist translation, rotation and fingers a third each)
    velocity_weighting: str = "uniform"
    flow_samples: int = 1  # noised copies of each target per step (1: the paper)
    schedule: str = "constant"  # after warm-up: "constant" (the paper) or "cosine" (decays to 0 at `steps`)
    precision: str = "bf16"  # autocast on devices with bf16 support; float32 elsewhere
    seed: int = 0
    # Training augmentations that keep each grasp valid (data/samples.augment; 0: off, the paper)
    augment_roll_deg: float = 0.0  # the view, its points and the grasp rolled about the optical axis
    augment_colour_jitter: float = 0.0  # per-channel RGB gain in [1 - j, 1 + j]
    # Where each training query falls (data/samples.SampleParams.query): "mask" (the paper's,
    # anywhere on the object), "contact" (where the grasp's fingertips touch it) or "click"
    # (the entry's own click, where evaluation queries it)
    query: str = "mask"
    # Each entry's sample made once, before the first step, and kept in memory; every epoch is a
    # seeded permutation of them (training/loop.py). For configs whose samples stay the same
    # between epochs (query "click", no augmentation); only the crop's point subset is then
    # fixed. The image is kept only when the model reads it.
    sample_cache: bool = False

    POINT_ENCODER_LR_FACTOR = 4.0  # the paper's: PointNeXt learns at 4x the rest's rate

    def __post_init__(self) -> None:
        for name, allowed in (
            ("schedule", ("constant", "cosine")),
            ("query", QUERIES),
            ("velocity_weighting", ("uniform", "groups")),
        ):
            if getattr(self, name) not in allowed:
                raise InputError(
                    f"train.{name} {getattr(self, name)!r}: expected one of {', '.join(allowed)}"
                )
        augmented = self.augment_roll_deg or self.augment_colour_jitter
        if self.sample_cache and (self.query != "click" or augmented):
            raise InputError(
                "train.sample_cache: expected train.query click and no augmentation "
                "(a cached sample would freeze a random query or augmentation)"
            )

    def with_lr(self, lr: float) -> TrainConfig:
        """This config at learning rate ``lr``, the point encoder's at the paper's 4x of it."""
        return replace(self, lr=lr, lr_point_encoder=self.POINT_ENCODER_LR_FACTOR * lr)

    @classmethod
    def small(cls) -> TrainConfig:
        """For the small model on a CPU: a few thousand steps of small batches, so the warm-up and
        the EMA (half-life about 700 steps) start early enough to matter in such a run."""
        return cls(steps=2000, batch_size=8, warmup=100, ema_decay=0.999, ema_start=200)


class Trainer:
    def __init__(
        self,
        model: HugModel,
        kin: HandKinematics | None,
        normaliser: Normaliser,
        cfg: TrainConfig,
        device: str | torch.device = "cpu",
    ) -> None:
        self.model, self.kin, self.normaliser, self.cfg = model.to(device), kin, normaliser, cfg
        self.forward: nn.Module = self.model  # what the step calls: the model, or its DDP wrapper
        self.device = torch.device(device)
        points = model.scene.points  # absent in the "RGB only" ablation
        point = [p for p in points.parameters() if p.requires_grad] if points is not None else []
        ids = {id(p) for p in point}
        rest = [p for p in model.parameters() if p.requires_grad and id(p) not in ids]
        self.optimizer = torch.optim.AdamW(
            [{"params": rest, "lr": cfg.lr}, {"params": point, "lr": cfg.lr_point_encoder}],
            weight_decay=cfg.weight_decay,
        )
        self.scheduler = torch.optim.lr_scheduler.LambdaLR(self.optimizer, self._lr_factor)
        self.ema = {k: v.detach().clone() for k, v in self._trainable().items()}
        self.generator = torch.Generator(device="cpu").manual_seed(cfg.seed)
        self.step_count = 0
        self.autocast = (
            cfg.precision == "bf16" and self.device.type == "cuda" and torch.cuda.is_bf16_supported()
        )

    def _lr_factor(self, step: int) -> float:
        warm = min(1.0, (step + 1) / max(self.cfg.warmup, 1))
        if self.cfg.schedule == "cosine":
            return warm * 0.5 * (1 + math.cos(math.pi * min(step / self.cfg.steps, 1.0)))
        return warm

    def _trainable(self) -> dict[str, torch.Tensor]:
        names = {id(p): n for n, p in self.model.named_parameters() if p.requires_grad}
        return {names[id(p)]: p for group in self.optimizer.param_groups for p in group["params"]}

    def step(self, batch: dict) -> LossParts:
        self.model.train()
        batch = {k: v.to(self.device) if torch.is_tensor(v) else v for k, v in batch.items()}
        # Each scene is encoded once and its target noised flow_samples times (the model's flow
        # shares the scene's keys across its samples): more flow-time coverage per encoder pass.
        x0 = self.normaliser.normalise(batch["target"]).repeat_interleave(self.cfg.flow_samples, 0)
        b = len(x0)
        noise = torch.randn(b, x0.shape[1], generator=self.generator).to(self.device)
        t = torch.rand(b, generator=self.generator).to(self.device)
        drop = None  # condition dropout: the scenes the null scene replaces (none drawn without it)
        if self.model.cfg.guidable:
            drop = torch.rand(len(batch["target"]), generator=self.generator) < self.model.cfg.cond_dropout
            drop = drop.to(self.device)
        with torch.autocast(self.device.type, dtype=torch.bfloat16, enabled=self.autocast):
            v = self.forward(batch, interpolate(x0, noise, t), t, drop=drop)
        parts = flow_matching_loss(
            v.float(),
            x0,
            noise,
            t,
            self.kin,
            normaliser=self.normaliser,
            landmark_weight=self.cfg.landmark_weight,
            weighting=self.cfg.velocity_weighting,
        )
        if not torch.isfinite(parts.total):  # before the update: the weights stay finite
            keys = [str(k) for k in batch.get("key", [])]
            shown = ", ".join(keys[:4]) + (f" and {len(keys) - 4} more" if len(keys) > 4 else "")
            raise InputError(
                f"step {self.step_count + 1}: the loss is {parts.total.item()} (not finite) on the "
                f"batch of entries {shown or '(unnamed)'}; the weights are those of step {self.step_count}"
            )
        self.optimizer.zero_grad(set_to_none=True)
        parts.total.backward()
        nn.utils.clip_grad_norm_(self.model.parameters(), self.cfg.clip)
        self.optimizer.step()
        self.scheduler.step()
        self.step_count += 1
        self._update_ema()
        return parts

    @torch.no_grad()
    def _update_ema(self) -> None:
        params = self._trainable()
        if self.step_count < self.cfg.ema_start:
            for k, p in params.items():  # before the EMA starts it tracks the weights
                self.ema[k].copy_(p)
            return
        for k, p in params.items():
            self.ema[k].lerp_(p, 1 - self.cfg.ema_decay)

    def ema_state_dict(self) -> dict[str, torch.Tensor]:
        """The model's state dict with the EMA weights in place of the trained ones."""
        state: dict[str, torch.Tensor] = self.model.state_dict()
        return {k: self.ema.get(k, v) for k, v in state.items()}

    # --- exact resume ---------------------------------------------------------------------

    def save_state(self, folder: Path) -> None:
        """``trainer_state.*`` in ``folder`` (``io.checkpoint.save_trainer_state``): raw weights,
        EMA, optimiser, generator, step and scheduler."""
        tensors = {f"model/{k}": v for k, v in self.model.state_dict().items()}
        tensors |= {f"ema/{k}": v for k, v in self.ema.items()}
        opt = self.optimizer.state_dict()
        for pid, state in opt["state"].items():
            for name, value in state.items():
                tensors[f"optim/{pid}/{name}"] = value if torch.is_tensor(value) else torch.tensor(value)
        tensors["rng"] = self.generator.get_state()
        doc = {
            "step": self.step_count,
            "scheduler": self.scheduler.state_dict(),
            "param_groups": opt["param_groups"],
            "train": asdict(self.cfg),
        }
        save_trainer_state(folder, tensors, doc)

    def load_state(self, folder: Path) -> None:
        arrays, doc = load_trainer_state(folder)
        tensors = {k: torch.from_numpy(v) for k, v in arrays.items()}
        self.model.load_state_dict({k[6:]: v for k, v in tensors.items() if k.startswith("model/")})
        for k in self.ema:
            self.ema[k].copy_(tensors[f"ema/{k}"])
        state: dict[int, dict] = {}
        for key, value in tensors.items():
            if key.startswith("optim/"):
                _, pid, name = key.split("/", 2)
                state.setdefault(int(pid), {})[name] = value
        self.optimizer.load_state_dict({"state": state, "param_groups": doc["param_groups"]})
        self.scheduler.load_state_dict(doc["scheduler"])
        self.generator.set_state(tensors["rng"])
        self.step_count = int(doc["step"])
