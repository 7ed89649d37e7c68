"""Per-dimension normalisation of the 99-d grasp state, with statistics from the data.

The statistics are computed once from training samples and saved with the checkpoint, so that
prediction denormalises exactly as training normalised.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import torch

from hug_grasp.data.grasp_state import STATE_DIM


@dataclass(frozen=True)
class Normaliser:
    mean: torch.Tensor  # (99,)
    std: torch.Tensor  # (99,), floored so constant dimensions stay finite

    @classmethod
    def fit(cls, samples: Iterable[dict], limit: int = 10_000, floor: float = 1e-3) -> Normaliser:
        """Mean and standard deviation of the first ``limit`` samples' targets (Welford-free:
        the targets are few and small)."""
        targets = []
        for k, s in enumerate(samples):
            if k >= limit:
                break
            targets.append(torch.as_tensor(s["target"]).double())
        if not targets:
            raise ValueError("no samples to compute normalisation statistics from")
        x = torch.stack(targets)
        std = x.std(0, unbiased=False) if len(x) > 1 else torch.ones(STATE_DIM, dtype=x.dtype)
        return cls(x.mean(0).float(), std.clamp_min(floor).float())

    def normalise(self, x: torch.Tensor) -> torch.Tensor:
        return (x - self.mean.to(x)) / self.std.to(x)

    def denormalise(self, z: torch.Tensor) -> torch.Tensor:
        return z * self.std.to(z) + self.mean.to(z)

    def state_dict(self) -> dict[str, torch.Tensor]:
        return {"target_mean": self.mean, "target_std": self.std}

    @classmethod
    def from_state_dict(cls, state: dict[str, torch.Tensor]) -> Normaliser:
        return cls(state["target_mean"], state["target_std"])
