"""Fitting MANO to 3-D hand landmarks, many frames in one optimisation (the paper's data pipeline).

Per frame the wrist is fixed from tracking: MANO joint 0 sits on the tracked wrist and the root
rotation is the least-squares (Kabsch) rotation of the palm (wrist, index/middle/ring/pinky
MCP) onto the tracked palm. The 15 finger rotations and a shape β of every frame are then
optimised by L-BFGS (history 10) on

    Σ_frames  Σ_k w_k |x_k − y_k|² / Σ_k w_k      (millimetres²)

with weight 5 on the fingertips, 1 elsewhere and 0 on the wrist and thumb CMC (Aria tracks
neither like MANO). Frames are independent problems; ``fitting.lbfgs`` runs one L-BFGS per
frame, all in the same batched forward/backward passes, so a recording costs about what one
frame costs (the paper runs them one after another; ``fit_sequential`` keeps that loop).

**The anatomy prior.** Finger rotations are parametrised by their anatomical angles (twist,
spread, bend about each joint's template frame, docs/conventions.md §9), R = A·Rxyz(e)·Aᵀ. The
paper adds the prior as a linear hinge with λ = 2·10⁴ (``prior="soft"``). On noise-free
landmarks of poses inside the limits that stalls L-BFGS on the hinges' kinks (measured on the
synthetic world: 9.6 mm fingertip error with λ = 2·10⁴, 0.35 mm with λ = 100, 0.05 mm with no
prior). The default ``prior="box"`` is the λ → ∞ limit: the limits become bounds (projected
L-BFGS), the objective stays smooth, and the fit is anatomical by construction (anatomy loss 0).

The fitted angles are then re-posed with the fixed canonical β (``final_betas``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from aria2mano.fitting.lbfgs import minimize_batched
from aria2mano.hand.anatomy import anatomy_frames, anatomy_penalty, joint_euler_angles, limit_tensors
from aria2mano.hand.landmarks import OPENPOSE21_NAMES
from aria2mano.hand.layer import ManoLayer
from aria2mano.hand.poses import euler_to_local

TIPS = [OPENPOSE21_NAMES.index(n) for n in ("thumb_tip", "index_tip", "middle_tip", "ring_tip", "pinky_tip")]
PALM = [OPENPOSE21_NAMES.index(n) for n in ("wrist", "index_mcp", "middle_mcp", "ring_mcp", "pinky_mcp")]
MASKED = [OPENPOSE21_NAMES.index(n) for n in ("wrist", "thumb_cmc")]


@dataclass(frozen=True)
class FitParams:
    tip_weight: float = 5.0
    anatomy_weight: float = 2e4  # λ
    fit_shape: bool = True  # optimise β (then replaced by the canonical β)
    prior: str = "box"  # "box": limits as bounds; "soft": the paper's hinge with anatomy_weight
    max_iter_cold: int = 50
    max_iter_warm: int = 20
    history: int = 10
    gtol: float = 1e-7  # projected-gradient tolerance (mm² per radian)
    ftol: float = 1e-9  # relative change of a frame's objective


@dataclass(frozen=True)
class FitResult:
    """Per frame (N): ``global_rotation`` (N, 3, 3), ``finger_rotations`` (N, 15, 3, 3) local,
    ``wrist_position`` (N, 3) and ``landmarks`` (N, 21, 3) with the canonical β, in the frame of
    the input landmarks; ``fingertip_error_m`` (N,) mean tip distance of the fit (fitted β);
    ``anatomy_loss`` (N,) mean hinge penalty (rad); ``betas`` (N, 10) the fitted shapes."""

    global_rotation: np.ndarray
    finger_rotations: np.ndarray
    wrist_position: np.ndarray
    landmarks: np.ndarray
    fingertip_error_m: np.ndarray
    anatomy_loss: np.ndarray
    betas: np.ndarray
    iterations: int

    @property
    def quality(self) -> np.ndarray:
        """Geometric mean of fingertip error (m) and anatomy loss, the paper's frame score
        (lower is better); a zero anatomy loss is floored at 1e-6 rad so errors still rank."""
        return np.sqrt(self.fingertip_error_m * np.maximum(self.anatomy_loss, 1e-6))


def kabsch(source: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Rotations R (B, 3, 3) minimising Σ |R (s − s̄) − (t − t̄)|² for (B, P, 3) point sets."""
    s = source - source.mean(1, keepdim=True)
    t = target - target.mean(1, keepdim=True)
    u, _, vt = torch.linalg.svd(s.transpose(1, 2) @ t)
    d = torch.sign(torch.linalg.det(vt.transpose(1, 2) @ u.transpose(1, 2)))
    fix = torch.diag_embed(torch.stack([torch.ones_like(d), torch.ones_like(d), d], -1))
    return vt.transpose(1, 2) @ fix @ u.transpose(1, 2)


class ManoFitter:
    """Fits MANO to landmark sequences of one hand model and side."""

    def __init__(self, layer: ManoLayer, params: FitParams | None = None) -> None:
        self.layer = layer
        self.params = params or FitParams()
        dtype = layer.v_template.dtype
        rest = layer.j_template.detach().cpu().numpy()
        self.frames = torch.as_tensor(anatomy_frames(rest, layer.side), dtype=dtype)
        w = torch.ones(21, dtype=dtype)
        w[TIPS] = self.params.tip_weight
        w[MASKED] = 0.0
        self.weights = w

    def rotations(self, euler: torch.Tensor) -> torch.Tensor:
        """(N, 15, 3) anatomical angles -> (N, 15, 3, 3) local rotations."""
        return euler_to_local(euler, self.frames, self.layer.side)

    def _pose(self, betas: torch.Tensor, root: torch.Tensor, euler: torch.Tensor, wrist: torch.Tensor):
        out = self.layer(betas.expand(len(root), 10), root, self.rotations(euler), tips_only=True)
        return out.landmarks - out.landmarks[:, :1] + wrist[:, None]

    def root_rotation(self, target: torch.Tensor, betas: torch.Tensor) -> torch.Tensor:
        """Kabsch rotation of the rest palm onto the tracked palm, per frame."""
        zero = torch.zeros(1, 45, dtype=target.dtype)
        rest = self.layer(betas[None], None, zero, tips_only=True).landmarks[:, PALM]
        return kabsch(rest.expand(len(target), -1, -1), target[:, PALM])

    def fit(
        self,
        landmarks: np.ndarray,
        valid: np.ndarray | None = None,
        final_betas: np.ndarray | None = None,
        init: np.ndarray | None = None,
    ) -> FitResult:
        """Fit (N, 21, 3) OpenPose landmarks in metres; ``valid`` (N, 21) masks missing ones.
        ``init`` (N, 15, 3, 3) local rotations warm-start the fingers (budget ``max_iter_warm``)."""
        p = self.params
        dtype = self.layer.v_template.dtype
        n = len(landmarks)
        y = torch.as_tensor(landmarks, dtype=dtype)
        w = self.weights.expand(n, 21).clone()
        if valid is not None:
            w = w * torch.as_tensor(valid, dtype=dtype)
        w = w / w.sum(1, keepdim=True).clamp_min(1e-9)
        y = torch.nan_to_num(y)
        wrist = y[:, 0]
        with torch.no_grad():
            root = self.root_rotation(y, torch.zeros(10, dtype=dtype))
        if init is None:
            start = torch.zeros(n, 15, 3, dtype=dtype)
        else:
            start = joint_euler_angles(torch.as_tensor(init, dtype=dtype), self.frames, self.layer.side)
        lower, upper = limit_tensors(dtype, torch.device("cpu"))
        n_shape = 10 if p.fit_shape else 0
        box = p.prior == "box"
        inf = torch.full((n_shape,), 3.0, dtype=dtype)
        lo = torch.cat([lower.reshape(-1) if box else torch.full((45,), -torch.inf, dtype=dtype), -inf])
        hi = torch.cat([upper.reshape(-1) if box else torch.full((45,), torch.inf, dtype=dtype), inf])
        x0 = torch.cat([start.reshape(n, 45), torch.zeros(n, n_shape, dtype=dtype)], 1)

        def unpack(x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
            euler = x[:, :45].reshape(-1, 15, 3)
            betas = x[:, 45:] if n_shape else torch.zeros(len(x), 10, dtype=dtype)
            return euler, betas

        def objective(x: torch.Tensor) -> torch.Tensor:
            euler, betas = unpack(x)
            err_mm2 = ((self._pose(betas, root, euler, wrist) - y) * 1000.0).pow(2).sum(-1)
            loss = (err_mm2 * w).sum(-1)
            if p.prior == "soft":
                loss = loss + p.anatomy_weight * anatomy_penalty(euler).mean(-1)
            return loss

        budget = p.max_iter_warm if init is not None else p.max_iter_cold
        res = minimize_batched(
            objective, x0, lower=lo, upper=hi, max_iter=budget, history=p.history, gtol=p.gtol, ftol=p.ftol
        )
        with torch.no_grad():
            euler, betas = unpack(res.x)
            x = self._pose(betas, root, euler, wrist)
            tip_err = (x[:, TIPS] - y[:, TIPS]).norm(dim=-1)
            tip_w = (
                torch.ones_like(tip_err) if valid is None else torch.as_tensor(valid[:, TIPS], dtype=dtype)
            )
            tip_err = (tip_err * tip_w).sum(1) / tip_w.sum(1).clamp_min(1)
            anatomy = anatomy_penalty(euler).mean(-1)
            canon = torch.zeros(n, 10, dtype=dtype)
            if final_betas is not None:
                canon[:] = torch.as_tensor(final_betas, dtype=dtype)
            final = self._pose(canon, root, euler, wrist)
            rot = self.rotations(euler)
        return FitResult(
            root.numpy(),
            rot.numpy(),
            wrist.numpy(),
            final.numpy(),
            tip_err.numpy(),
            anatomy.numpy(),
            betas.numpy().copy(),
            res.iterations,
        )

    def fit_sequential(self, landmarks: np.ndarray, final_betas: np.ndarray | None = None) -> list[FitResult]:
        """The paper's per-frame loop: one L-BFGS per frame, warm-started from the previous one.
        Kept as the reference the batched fit is measured against."""
        results, init = [], None
        for k in range(len(landmarks)):
            r = self.fit(landmarks[k : k + 1], final_betas=final_betas, init=init)
            init = r.finger_rotations
            results.append(r)
        return results
