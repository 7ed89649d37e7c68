"""The flow-matching loss of the paper (the paper's training section).

Rectified flow between data x₀ (the normalised 99-d grasp state) and noise ε ~ N(0, I):
x_t = (1 − t)·x₀ + t·ε, whose velocity is v = ε − x₀. The model predicts v from x_t and t;
the loss is

    MSE(v̂, v) + λ · (1 − t) · L1(landmarks(x̂₀), landmarks(x₀)),   x̂₀ = x_t − t·v̂, λ = 20,

with the 21 landmarks posed by the canonical hand's kinematics from the denormalised state,
relative to the query point (metres). The (1 − t) weight trusts the one-step estimate x̂₀
only near the data end of the path.

The MSE is over the 99 numbers (``weighting="uniform"``, the paper's), so the 90 of the finger
rotations carry 91 % of it; ``"groups"`` averages each group's MSE instead (wrist translation,
wrist rotation, fingers: a third each), so the wrist pose, which decides whether a grasp
reaches the object, weighs as much as the fingers.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from hug_grasp.data.grasp_state import GROUPS
from hug_grasp.data.normalise import Normaliser
from hug_grasp.hand.kinematics import HandKinematics, decode_state


def state_landmarks(state: torch.Tensor, kin: HandKinematics) -> torch.Tensor:
    """Denormalised (B, 99) states -> (B, 21, 3) landmarks relative to the query point."""
    return kin(*decode_state(state))


def interpolate(x0: torch.Tensor, noise: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
    """x_t on the straight path from data (t = 0) to noise (t = 1); t is (B,)."""
    return (1 - t[:, None]) * x0 + t[:, None] * noise


@dataclass(frozen=True)
class LossParts:
    total: torch.Tensor
    velocity: torch.Tensor
    landmarks: torch.Tensor  # mean L1 over coordinates, metres, unweighted


def flow_matching_loss(
    v_pred: torch.Tensor,
    x0: torch.Tensor,
    noise: torch.Tensor,
    t: torch.Tensor,
    kin: HandKinematics | None,
    *,
    normaliser: Normaliser,
    landmark_weight: float = 20.0,
    weighting: str = "uniform",
) -> LossParts:
    """Loss of predicted velocities (B, 99) for normalised data ``x0``, ``noise`` and times ``t``.
    ``kin=None`` (or weight 0) drops the 3-D term (the paper's ablation); ``weighting`` as in the
    module docstring."""
    error = (v_pred - (noise - x0)) ** 2
    if weighting == "groups":
        # torch.split's stub types the sizes int | list[int]; the tuple GROUPS works as well.
        velocity = torch.stack([part.mean() for part in torch.split(error, GROUPS, -1)]).mean()  # pyright: ignore[reportArgumentType]
    else:
        velocity = error.mean()
    if kin is None or landmark_weight == 0:
        zero = velocity.new_zeros(())
        return LossParts(velocity, velocity, zero)
    x_hat = interpolate(x0, noise, t) - t[:, None] * v_pred
    pred = state_landmarks(normaliser.denormalise(x_hat), kin)
    with torch.no_grad():
        true = state_landmarks(normaliser.denormalise(x0), kin)
    l1 = (pred - true).abs().mean(dim=(1, 2))  # (B,)
    landmarks = ((1 - t) * l1).mean()
    return LossParts(velocity + landmark_weight * landmarks, velocity, l1.mean())
