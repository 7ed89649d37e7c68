"""Batched retargeting: robot joint angles whose links reach target points, within limits.

Objective, per grasp: Σ_c w_c · Huber_δ(‖p_c(q) − t_c‖) over the config's correspondences (a
robot link origin and a MANO landmark, both in the robot hand frame; positions in the palm
frame double as palm-to-joint vectors), with couplings q_coupled = m · q_source + b applied
inside the kinematics and the actuated joints kept in their limits.

Solver: projected Levenberg–Marquardt, every grasp of the batch at once. The Jacobian is
analytic (axis × lever arm per revolute joint, couplings by the chain rule); Huber is handled
by iteratively reweighted least squares; a step is kept only where it lowers the grasp's cost,
the damping adapts per grasp, and a grasp stops once its cost stalls. Warm start from ``q0``
(a previous solution for sequences) or from several fixed starts, keeping the best.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from hug_grasp.robots.config import RobotHandConfig
from hug_grasp.robots.kinematics import TreeKinematics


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
            from hug_grasp.errors import InputError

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

    def points_jacobian(self, q: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Correspondence points (B, L, 3) and d points / d q_actuated (B, 3L, n), couplings
        included by the chain rule."""
        p, J = self.kin.points_jacobian(self.full(q), self.links, self.config.palm_link)
        return p, J.reshape(len(p), -1, J.shape[-1]) @ self.A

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


def retarget(
    hand: RobotHand,
    targets: np.ndarray | torch.Tensor,
    q0: np.ndarray | None = None,
    max_iters: int | None = None,
    huber_delta: float | None = None,
    tolerance: float | None = None,
) -> RetargetResult:
    """Solve for (B, L, 3) targets in the robot hand frame (the config's correspondence order).

    Without a warm start each grasp is solved from the open pose; grasps left more than 1 mm off
    are solved again from mid-range and from a flexed pose, keeping the best (one start alone
    can end in a local minimum)."""
    if q0 is not None:
        return _solve(hand, targets, q0, max_iters, huber_delta, tolerance)
    t = np.asarray(targets)
    result = _solve(hand, t, hand.config.open, max_iters, huber_delta, tolerance)
    # Grasps left with a fingertip more than 1 mm off try again from mid-range and a flexed pose.
    retry = np.flatnonzero(result.error_m.max(1, initial=0) > 1e-3)
    if len(retry):
        lo, hi = hand.config.lower, hand.config.upper
        for start in ((lo + hi) / 2, lo + 0.75 * (hi - lo)):
            again = _solve(hand, t[retry], start, max_iters, huber_delta, tolerance)
            better = again.cost < result.cost[retry]
            for name in ("q", "q_full", "error_m", "cost"):
                getattr(result, name)[retry[better]] = getattr(again, name)[better]
            result.iterations = max(result.iterations, again.iterations)
    return result


def _solve(
    hand: RobotHand,
    targets: np.ndarray | torch.Tensor,
    q0: np.ndarray,
    max_iters: int | None,
    huber_delta: float | None,
    tolerance: float | None,
) -> RetargetResult:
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

    damping = torch.full((b,), 1e-3, dtype=torch.float64)
    points, J = hand.points_jacobian(q)  # kept for each grasp's current q: one kinematics pass a step
    errors = points - t
    cost = cost_of(errors)
    iterations = 0
    done = torch.zeros(b, dtype=torch.bool)
    for iterations in range(1, max_iters + 1):  # noqa: B007
        a = torch.nonzero(~done)[:, 0]  # only the grasps still improving are computed
        q_new = _lm_step(hand, q[a], J[a], errors[a], damping[a], w, delta)
        points_new, J_new = hand.points_jacobian(q_new)
        errors_new = points_new - t[a]
        cost_new = cost_of(errors_new)
        better = cost_new < cost[a]
        improvement = (cost[a] - cost_new).clamp_min(0)
        q[a] = torch.where(better[:, None], q_new, q[a])
        J[a] = torch.where(better[:, None, None], J_new, J[a])
        errors[a] = torch.where(better[:, None, None], errors_new, errors[a])
        cost[a] = torch.where(better, cost_new, cost[a])
        damping[a] = torch.where(better, damping[a] / 3, damping[a] * 4).clamp(1e-9, 1e9)
        # A grasp is done when its cost is at the numerical floor, stalls, or no step helps.
        done[a] = (cost[a] < 1e-14) | (better & (improvement < tolerance)) | (damping[a] > 1e4)
        if bool(done.all()):
            break
    return RetargetResult(
        q.numpy(), hand.full(q).numpy(), errors.norm(dim=-1).numpy(), cost.numpy(), iterations
    )


def _lm_step(
    hand: RobotHand,
    q: torch.Tensor,
    J: torch.Tensor,
    errors: torch.Tensor,
    damping: torch.Tensor,
    w: torch.Tensor,
    delta: float,
) -> torch.Tensor:
    """One damped Gauss–Newton step of the Huber objective (as IRLS) from q with Jacobian J
    (B, 3L, n), within the limits."""
    b, n = q.shape
    d = errors.norm(dim=-1)
    W = (w * torch.where(d <= delta, torch.ones_like(d), delta / d.clamp_min(1e-12))).repeat_interleave(3, 1)
    JtW = J.transpose(1, 2) * W[:, None]
    H = JtW @ J
    g = (JtW @ errors.reshape(b, -1, 1))[..., 0]
    eye = torch.eye(n, dtype=torch.float64)
    H = H + damping[:, None, None] * (torch.diagonal(H, dim1=1, dim2=2).diag_embed() + 1e-9 * eye)
    # Joints at a limit that the descent direction pushes further out are held there (an
    # active set); clamping their step instead would stall the free joints' progress too.
    held = ((q <= hand.lower + 1e-12) & (g > 0)) | ((q >= hand.upper - 1e-12) & (g < 0))
    free = (~held).to(H.dtype)
    H = H * free[:, :, None] * free[:, None, :] + torch.diag_embed(1 - free)
    return (q + torch.linalg.solve(H, -g * free)).clamp(hand.lower, hand.upper)
