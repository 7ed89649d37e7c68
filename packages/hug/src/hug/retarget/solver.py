"""Batched retargeting: robot joint angles whose links reach target points, within limits.

Objective, per grasp: Σ_c w_c · Huber_δ(‖p_c(q) − t_c‖) over the config's correspondences (a
robot link origin and a MANO landmark, both in the robot hand frame; positions in the palm
frame double as palm-to-joint vectors), with couplings q_coupled = m · q_source + b applied
inside the kinematics and the actuated joints kept in their limits.

Solver: projected Levenberg–Marquardt, every grasp of the batch at once. The Jacobian comes from
forward differences in one batched forward-kinematics call (n + 1 configurations per grasp);
Huber is handled by iteratively reweighted least squares; a step is kept only where it lowers
the grasp's cost, and the damping adapts per grasp. Warm start from ``q0`` (the open pose, or a
previous solution for sequences).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from hug.robots.config import RobotHandConfig
from hug.robots.kinematics import TreeKinematics


class RobotHand:
    """A robot hand config with its kinematics: actuated joints in, link points out."""

    def __init__(self, config: RobotHandConfig) -> None:
        self.config = config
        self.kin = TreeKinematics(config.urdf.read_text(), str(config.urdf))
        source = str(config.path)
        links = [config.palm_link, *config.tip_links.values(), *(c.link for c in config.correspondences)]
        self.kin.require(links, source)
        names = self.kin.joint_names
        unknown = [j for j in config.joints + [c.name for c in config.coupled] if j not in names]
        if unknown:
            from hug.errors import InputError

            raise InputError(f"{source}: joint {unknown[0]!r} is not a movable joint of {config.urdf}")
        n_full = len(names)
        # full q = A @ q_actuated + b; joints neither actuated nor coupled stay at 0
        self.A = torch.zeros(n_full, len(config.joints), dtype=torch.float64)
        self.b = torch.zeros(n_full, dtype=torch.float64)
        for k, name in enumerate(config.joints):
            self.A[names.index(name), k] = 1.0
        for c in config.coupled:
            self.A[names.index(c.name), config.joints.index(c.source)] = c.multiplier
            self.b[names.index(c.name)] = c.offset
        self.lower = torch.as_tensor(config.lower)
        self.upper = torch.as_tensor(config.upper)
        self.links = [c.link for c in config.correspondences]
        self.weights = torch.tensor([c.weight for c in config.correspondences], dtype=torch.float64)
        self.tip_links = list(config.tip_links.values())

    def full(self, q: torch.Tensor | np.ndarray) -> torch.Tensor:
        return torch.as_tensor(q, dtype=torch.float64) @ self.A.T + self.b

    def points(self, q: torch.Tensor | np.ndarray, links: list[str] | None = None) -> torch.Tensor:
        """(B, n_actuated) -> (B, L, 3) link origins in the robot hand (palm) frame."""
        return self.kin.points(self.full(q), links or self.links, self.config.palm_link)


@dataclass
class RetargetResult:
    q: np.ndarray  # (B, n_actuated) radians, within limits
    q_full: np.ndarray  # (B, n_urdf_joints), couplings applied
    error_m: np.ndarray  # (B, L) per-correspondence distance, metres
    cost: np.ndarray  # (B,) final objective
    iterations: int


def retarget(hand: RobotHand, targets: np.ndarray | torch.Tensor, q0: np.ndarray | None = None,
             max_iters: int | None = None, huber_delta: float | None = None,
             tolerance: float | None = None) -> RetargetResult:  # fmt: skip
    """Solve for (B, L, 3) targets in the robot hand frame (the config's correspondence order).

    Without a warm start each grasp is solved from the open pose and from mid-range (one batch)
    and keeps the better: a flexed grasp can trap a solver started open in a local minimum."""
    if q0 is not None:
        return _solve(hand, targets, q0, max_iters, huber_delta, tolerance)
    t = np.asarray(targets)
    starts = [hand.config.open, (hand.config.lower + hand.config.upper) / 2]
    q0s = np.concatenate([np.broadcast_to(s, (len(t), len(s))) for s in starts])
    both = _solve(hand, np.concatenate([t] * len(starts)), q0s, max_iters, huber_delta, tolerance)
    pick = both.cost.reshape(len(starts), len(t)).argmin(0) * len(t) + np.arange(len(t))
    return RetargetResult(
        both.q[pick], both.q_full[pick], both.error_m[pick], both.cost[pick], both.iterations
    )


def _solve(hand: RobotHand, targets: np.ndarray | torch.Tensor, q0: np.ndarray, max_iters: int | None,
           huber_delta: float | None, tolerance: float | None) -> RetargetResult:  # fmt: skip
    params = hand.config.retarget
    max_iters = max_iters or int(params["max_iters"])
    delta = float(huber_delta or params["huber_delta"])
    tolerance = float(tolerance if tolerance is not None else params["tolerance"])
    t = torch.as_tensor(np.asarray(targets), dtype=torch.float64)
    b, n = t.shape[0], len(hand.config.joints)
    q = torch.as_tensor(q0, dtype=torch.float64).expand(b, n).clone()
    q = q.clamp(hand.lower, hand.upper)
    w = hand.weights

    def cost_of(errors: torch.Tensor) -> torch.Tensor:
        d = errors.norm(dim=-1)
        huber = torch.where(d <= delta, 0.5 * d**2, delta * (d - 0.5 * delta))
        return (w * huber).sum(-1)

    eps = 1e-7
    damping = torch.full((b,), 1e-3, dtype=torch.float64)
    eye = torch.eye(n, dtype=torch.float64)
    errors = hand.points(q) - t
    cost = cost_of(errors)
    iterations = 0
    for iterations in range(1, max_iters + 1):  # noqa: B007
        # Forward differences (float64), all grasps and joints in one forward-kinematics call.
        probes = (q[:, None] + eps * eye[None]).reshape(-1, n)
        moved = hand.points(probes).reshape(b, n, -1, 3)
        J = ((moved - (errors + t)[:, None]) / eps).permute(0, 2, 3, 1).reshape(b, -1, n)  # (B, 3L, n)
        d = errors.norm(dim=-1)
        irls = w * torch.where(d <= delta, torch.ones_like(d), delta / d.clamp_min(1e-12))  # Huber as IRLS
        W = irls.repeat_interleave(3, 1)
        r = errors.reshape(b, -1)
        JtW = J.transpose(1, 2) * W[:, None]
        H = JtW @ J
        g = (JtW @ r[..., None])[..., 0]
        H = H + damping[:, None, None] * (torch.diagonal(H, dim1=1, dim2=2).diag_embed() + 1e-9 * eye)
        step = torch.linalg.solve(H, -g)
        q_new = (q + step).clamp(hand.lower, hand.upper)
        errors_new = hand.points(q_new) - t
        cost_new = cost_of(errors_new)
        better = cost_new < cost
        q = torch.where(better[:, None], q_new, q)
        errors = torch.where(better[:, None, None], errors_new, errors)
        improvement = (cost - cost_new).clamp_min(0)
        cost = torch.where(better, cost_new, cost)
        damping = torch.where(better, damping / 3, damping * 4).clamp(1e-9, 1e9)
        if bool((improvement < tolerance).all()) and bool(better.any() | (damping > 1e6).all()):
            break
    return RetargetResult(
        q.numpy(), hand.full(q).numpy(), errors.norm(dim=-1).numpy(), cost.numpy(), iterations
    )
