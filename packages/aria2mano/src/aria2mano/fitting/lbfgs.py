"""L-BFGS for many independent small problems at once, with box constraints.

Each row of ``x`` (B, D) is its own problem: its own curvature history (the two-loop recursion
runs row-wise), its own step length (backtracking with the Armijo condition), its own
convergence test. One objective call evaluates every row, so B problems cost about as much as
one. (One L-BFGS over the concatenated rows would share a 10-pair history among all of them and
converge far more slowly.) Bounds are handled by projection: coordinates at a bound whose
gradient points outward are held fixed for the step.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch


@dataclass(frozen=True)
class LbfgsResult:
    x: torch.Tensor  # (B, D)
    loss: torch.Tensor  # (B,)
    iterations: int


def _value_and_grad(
    f: Callable[[torch.Tensor], torch.Tensor], x: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor]:
    x = x.detach().requires_grad_(True)
    loss = f(x)
    (grad,) = torch.autograd.grad(loss.sum(), x)
    return loss.detach(), grad


def minimize_batched(
    f: Callable[[torch.Tensor], torch.Tensor],
    x0: torch.Tensor,
    *,
    lower: torch.Tensor | None = None,
    upper: torch.Tensor | None = None,
    max_iter: int = 50,
    history: int = 10,
    gtol: float = 1e-7,
    ftol: float = 1e-9,
    max_backtracks: int = 20,
) -> LbfgsResult:
    """Minimise ``f`` (x (B, D) -> per-row losses (B,)) row by row from ``x0``."""
    lo = torch.full_like(x0, -torch.inf) if lower is None else lower.expand_as(x0)
    hi = torch.full_like(x0, torch.inf) if upper is None else upper.expand_as(x0)
    x = torch.minimum(torch.maximum(x0, lo), hi)
    loss, g = _value_and_grad(f, x)
    s_hist: list[torch.Tensor] = []
    y_hist: list[torch.Tensor] = []
    rho_hist: list[torch.Tensor] = []
    active = torch.ones(len(x), dtype=torch.bool)
    iterations = 0
    for iterations in range(1, max_iter + 1):  # noqa: B007 (reported)
        free = ~(((x <= lo) & (g > 0)) | ((x >= hi) & (g < 0)))
        q = g * free
        alphas = []
        for s, y, rho in zip(reversed(s_hist), reversed(y_hist), reversed(rho_hist), strict=True):
            a = rho * (s * q).sum(1, keepdim=True)
            q = q - a * y
            alphas.append(a)
        if s_hist:
            sy, yy = (s_hist[-1] * y_hist[-1]).sum(1, keepdim=True), (y_hist[-1] ** 2).sum(1, keepdim=True)
            gamma = torch.where(yy > 0, sy / yy.clamp_min(1e-30), torch.ones_like(sy))
        else:  # first step: unit length in the 1-norm, as torch's L-BFGS
            gamma = 1.0 / q.abs().sum(1, keepdim=True).clamp_min(1.0)
        r = gamma * q
        for s, y, rho, a in zip(s_hist, y_hist, rho_hist, reversed(alphas), strict=True):
            b = rho * (y * r).sum(1, keepdim=True)
            r = r + s * (a - b)
        d = -r * free
        descent = (d * g).sum(1, keepdim=True) < 0
        d = torch.where(descent, d, -g * free)
        step = torch.ones(len(x), 1, dtype=x.dtype)
        accepted = torch.zeros(len(x), dtype=torch.bool)
        x_new, loss_new = x.clone(), loss.clone()
        for _ in range(max_backtracks):
            trial = torch.minimum(torch.maximum(x + step * d, lo), hi)
            with torch.no_grad():
                trial_loss = f(trial)
            ok = (trial_loss <= loss + 1e-4 * (g * (trial - x)).sum(1)) & ~accepted & active
            x_new[ok], loss_new[ok] = trial[ok], trial_loss[ok]
            accepted |= ok
            if bool((accepted | ~active).all()):
                break
            step = torch.where(accepted[:, None], step, step * 0.5)
        active &= accepted  # a row with no acceptable step has converged as far as it can
        loss_new, g_new = _value_and_grad(f, x_new)
        s, y = x_new - x, g_new - g
        sy = (s * y).sum(1, keepdim=True)
        rho = torch.where(sy > 1e-12, 1.0 / sy.clamp_min(1e-12), torch.zeros_like(sy))
        s_hist.append(s * (rho > 0))
        y_hist.append(y * (rho > 0))
        rho_hist.append(rho)
        if len(s_hist) > history:
            s_hist.pop(0)
            y_hist.pop(0)
            rho_hist.pop(0)
        change = (loss - loss_new).abs() <= ftol * torch.maximum(loss.abs(), torch.ones_like(loss))
        pg = (g_new * ~(((x_new <= lo) & (g_new > 0)) | ((x_new >= hi) & (g_new < 0)))).abs().amax(1)
        active &= ~(change | (pg <= gtol))
        x, loss, g = x_new, loss_new, g_new
        if not bool(active.any()):
            break
    return LbfgsResult(x.detach(), loss, iterations)
