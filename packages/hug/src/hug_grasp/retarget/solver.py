"""Batched retargeting: robot joint angles whose links reach target points, within limits.

Objective, per grasp: Σ_c w_c · Huber_δ(‖p_c(q) − t_c‖) over the config's correspondences (a
robot link origin and a MANO landmark, both in the robot hand frame; positions in the palm
frame double as palm-to-joint vectors), with couplings q_coupled = m · q_source + b applied
inside the kinematics and the actuated joints kept in their limits.

Solver: projected Levenberg–Marquardt, every grasp of the batch at once. The Jacobian is
analytic (axis × lever arm per revolute joint, couplings by the chain rule); Huber is handled
by iteratively reweighted least squares; a step is kept only where it lowers the grasp's cost,
the damping adapts per grasp, and a grasp stops once its cost stalls.

Start: ``q0`` when given (a previous solution, for sequences); otherwise a table look-up. The
actuated joints fall into independent groups (the fingers: joints that move the same
correspondence links), and for each group a table of sampled angles and the link points they
reach gives the sample nearest to the targets (weighted squared distance, one matrix product).
Starting there, a few LM iterations finish the job and a local minimum far from the best one is
unlikely, so one start serves every grasp and a single-grasp call costs a handful of numpy
operations per iteration.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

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
        self.A = np.zeros((n_full, len(config.joints)))
        self.b = np.zeros(n_full)
        for k, name in enumerate(config.joints):
            self.A[names.index(name), k] = 1.0
        for c in config.coupled:
            self.A[names.index(c.name), config.joints.index(c.source)] = c.multiplier
            self.b[names.index(c.name)] = c.offset
        self.lower, self.upper = config.lower, config.upper
        self.links = [c.link for c in config.correspondences]
        self.weights = np.array([c.weight for c in config.correspondences], np.float64)
        self.tip_links = list(config.tip_links.values())

    @cached_property
    def groups(self) -> list[JointGroup]:
        """The independent joint groups and their start tables (built on the first retarget)."""
        return _joint_groups(self)

    def start(self, targets: np.ndarray) -> np.ndarray:
        """(B, L, 3) targets -> (B, n) starting angles: per joint group, the table's nearest sample."""
        t = np.asarray(targets, np.float64)
        q0 = np.tile(self.config.open, (len(t), 1))
        for group in self.groups:
            flat = (t[:, group.links] * np.sqrt(self.weights[group.links])[:, None]).reshape(len(t), -1)
            distance = group.norms[None] - 2 * flat @ group.points.T  # + |flat|², the same for every sample
            q0[:, group.joints] = group.q[np.argmin(distance, axis=1)]
        return q0

    def full(self, q) -> np.ndarray:
        """(B, n_actuated) -> (B, n_urdf_joints), couplings applied."""
        return np.asarray(q, np.float64) @ self.A.T + self.b

    def points_jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Correspondence points (B, L, 3) and d points / d q_actuated (B, 3L, n), couplings
        included by the chain rule."""
        p, J = self.kin.points_jacobian(self.full(q), self.links, self.config.palm_link)
        return p, J.reshape(len(p), -1, J.shape[-1]) @ self.A

    def points(self, q, links: list[str] | None = None) -> np.ndarray:
        """(B, n_actuated) -> (B, L, 3) link origins in the robot hand (palm) frame."""
        return self.kin.points(self.full(q), links or self.links, self.config.palm_link)


@dataclass(frozen=True)
class JointGroup:
    """Actuated joints that move the same correspondence links, and nothing else does; with a
    table of sampled angles and the (weighted) link points they reach."""

    joints: np.ndarray  # (k,) actuated joint indices
    links: np.ndarray  # (l,) correspondence indices
    q: np.ndarray  # (S, k) sampled angles within the limits
    points: np.ndarray  # (S, 3 l) the links' points, each scaled by √weight
    norms: np.ndarray  # (S,) squared norms of ``points``


def _joint_groups(hand: RobotHand, samples: int = 4096, seed: int = 0) -> list[JointGroup]:
    """Split the actuated joints into independent groups and tabulate each."""
    frames = [hand.kin.index[link] for link in hand.links]
    moves = (hand.kin.moves[frames].astype(float) @ (hand.A != 0)) > 0  # (L, n): joint j moves link c
    shared = moves.T.astype(int) @ moves.astype(int) > 0  # joints that move a common link
    _, label = connected_components(csr_matrix(shared), directed=False)
    rng = np.random.default_rng(seed)
    groups = []
    for r in np.unique(label):
        joints = np.flatnonzero(label == r)
        links = np.flatnonzero(moves[:, joints].any(1))
        if not len(links):
            continue  # a joint that moves no correspondence: it stays at its start
        count = min(samples, 32 ** len(joints))
        q = hand.config.open[None].repeat(count, 0)
        lo, hi = hand.lower[joints], hand.upper[joints]
        q[:, joints] = lo + (hi - lo) * rng.random((count, len(joints)))
        points = hand.points(q)[:, links] * np.sqrt(hand.weights[links])[None, :, None]
        flat = points.reshape(count, -1)
        groups.append(JointGroup(joints, links, q[:, joints], flat, (flat**2).sum(1)))
    return groups


@dataclass
class RetargetResult:
    q: np.ndarray  # (B, n_actuated) radians, within limits
    q_full: np.ndarray  # (B, n_urdf_joints), couplings applied
    error_m: np.ndarray  # (B, L) per-correspondence distance, metres
    cost: np.ndarray  # (B,) final objective
    iterations: int


def retarget(
    hand: RobotHand,
    targets: np.ndarray,
    *,
    q0: np.ndarray | None = None,
    max_iters: int | None = None,
    huber_delta: float | None = None,
    tolerance: float | None = None,
) -> RetargetResult:
    """Solve for (B, L, 3) targets in the robot hand frame (the config's correspondence order),
    from ``q0`` or, without one, from the joint groups' nearest table samples."""
    t = np.asarray(targets, np.float64)
    start = hand.start(t) if q0 is None else q0
    return _solve(hand, t, start, max_iters, huber_delta, tolerance)


def _solve(
    hand: RobotHand,
    targets: np.ndarray,
    q0: np.ndarray,
    max_iters: int | None,
    huber_delta: float | None,
    tolerance: float | None,
) -> RetargetResult:
    params = hand.config.retarget
    max_iters = max_iters or int(params["max_iters"])
    delta = float(huber_delta or params["huber_delta"])
    tolerance = float(tolerance if tolerance is not None else params["tolerance"])
    t = np.asarray(targets, np.float64)
    b, n = t.shape[0], len(hand.config.joints)
    q = np.clip(np.broadcast_to(np.asarray(q0, np.float64), (b, n)), hand.lower, hand.upper)
    w = hand.weights

    def cost_of(errors: np.ndarray) -> np.ndarray:
        d = np.linalg.norm(errors, axis=-1)
        huber = np.where(d <= delta, 0.5 * d**2, delta * (d - 0.5 * delta))
        return huber @ w

    damping = np.full(b, 1e-3)
    points, J = hand.points_jacobian(q)  # kept for each grasp's current q: one kinematics pass a step
    errors = points - t
    cost = cost_of(errors)
    iterations = 0
    done = np.zeros(b, bool)
    for iterations in range(1, max_iters + 1):  # noqa: B007
        a = np.flatnonzero(~done)  # only the grasps still improving are computed
        q_new = _lm_step(hand, q[a], J[a], errors[a], damping[a], w, delta)
        points_new, J_new = hand.points_jacobian(q_new)
        errors_new = points_new - t[a]
        cost_new = cost_of(errors_new)
        better = cost_new < cost[a]
        improvement = np.maximum(cost[a] - cost_new, 0)
        kept = a[better]
        q[kept], J[kept], errors[kept], cost[kept] = (
            q_new[better],
            J_new[better],
            errors_new[better],
            cost_new[better],
        )
        damping[a] = np.clip(np.where(better, damping[a] / 3, damping[a] * 4), 1e-9, 1e9)
        # A grasp is done when its cost is at the numerical floor, stalls, or no step helps.
        done[a] = (cost[a] < 1e-14) | (better & (improvement < tolerance)) | (damping[a] > 1e4)
        if done.all():
            break
    return RetargetResult(q, hand.full(q), np.linalg.norm(errors, axis=-1), cost, iterations)


def _lm_step(
    hand: RobotHand,
    q: np.ndarray,
    J: np.ndarray,
    errors: np.ndarray,
    damping: np.ndarray,
    w: np.ndarray,
    delta: float,
) -> np.ndarray:
    """One damped Gauss–Newton step of the Huber objective (as IRLS) from q with Jacobian J
    (B, 3L, n), within the limits."""
    b, n = q.shape
    d = np.linalg.norm(errors, axis=-1)
    W = np.repeat(w * np.where(d <= delta, 1.0, delta / np.maximum(d, 1e-12)), 3, axis=1)
    JtW = J.transpose(0, 2, 1) * W[:, None]
    H = JtW @ J
    g = (JtW @ errors.reshape(b, -1, 1))[..., 0]
    diagonal = np.einsum("bii->bi", H)
    eye = np.eye(n)
    H = H + (damping[:, None] * (diagonal + 1e-9))[:, :, None] * eye
    # Joints at a limit that the descent direction pushes further out are held there (an
    # active set); clamping their step instead would stall the free joints' progress too.
    held = ((q <= hand.lower + 1e-12) & (g > 0)) | ((q >= hand.upper - 1e-12) & (g < 0))
    free = (~held).astype(np.float64)
    H = H * free[:, :, None] * free[:, None, :] + (1 - free)[:, :, None] * eye
    return np.clip(q + np.linalg.solve(H, (-g * free)[..., None])[..., 0], hand.lower, hand.upper)
