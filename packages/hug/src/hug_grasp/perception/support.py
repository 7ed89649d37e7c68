"""Is the click on an object? The support surface (table) and the points raised off it.

The support plane is the plane most crop points farther than ``object_radius_m`` from the query
point q lie on (RANSAC over the crop's outer ring, where the table is); the object is what
stands more than ``above_support_m`` off it within ``object_radius_m`` of q. A click with no
point raised ``click_above_m`` within ``click_radius_m`` is on the support itself: ``hug predict``
refuses it for every method (a model would happily grasp the table), and the heuristic grasps
the raised points. An object wider than the ring fails this.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hug_grasp.errors import InputError


@dataclass(frozen=True)
class SupportParams:
    above_support_m: float = 0.01
    object_radius_m: float = 0.15
    click_radius_m: float = 0.03  # the click is on an object when points this near it are raised
    click_above_m: float = 0.002  # ... by this much (thin parts: a pan's bottom) off the support


def support_plane(points: np.ndarray, rng: np.random.Generator, trials: int = 200, tol_m: float = 0.005):
    """(unit normal, offset) of the plane with the most points within ``tol_m`` (n·p = d)."""
    best, best_count = None, -1
    for _ in range(trials):
        a, b, c = points[rng.choice(len(points), 3, replace=False)]
        n = np.cross(b - a, c - a)
        if np.linalg.norm(n) < 1e-9:
            continue
        n /= np.linalg.norm(n)
        count = int((np.abs(points @ n - n @ a) < tol_m).sum())
        if count > best_count:
            best, best_count = (n, float(n @ a)), count
    if best is None:
        raise InputError(
            "click: the observed points around it are degenerate (no support plane)", param="click"
        )
    return best


def support_of(
    query: np.ndarray, points: np.ndarray, seed: int, p: SupportParams = SupportParams()
) -> tuple[np.ndarray, float]:
    """(normal, offset) of the support under the object at ``query`` (camera frame, n·x = d), the
    normal toward the camera, so that n·x − d is the height above the support; an
    ``InputError`` when there is no surface around the object to stand on."""
    near = np.linalg.norm(points - query, axis=1) < p.object_radius_m
    if (~near).sum() < 3:
        raise InputError("click: no observed surface around the object to stand on", param="click")
    n, d = support_plane(points[~near], np.random.default_rng(seed))
    if d > 0:  # orient the normal toward the camera (the origin): n·0 - d > 0
        n, d = -n, -d
    return n, d


def object_points(
    query: np.ndarray,
    points: np.ndarray,
    seed: int,
    p: SupportParams = SupportParams(),
    support: tuple[np.ndarray, float] | None = None,
) -> np.ndarray:
    """The crop's points on the clicked object (camera frame); an ``InputError`` when the click
    is on the support surface or there is no surface around it to tell. ``support``: the plane
    ``support_of`` already found for these points (else it is found here)."""
    n, d = support if support is not None else support_of(query, points, seed, p)
    height = points @ n - d  # above the support, toward the camera
    near = np.linalg.norm(points - query, axis=1) < p.object_radius_m
    obj = points[near & (height > p.above_support_m)]
    raised = (np.linalg.norm(points - query, axis=1) < p.click_radius_m) & (height > p.click_above_m)
    if len(obj) < 10 or not raised.any():
        raise InputError(
            "click: the clicked point lies on the support surface, not on an object", param="click"
        )
    return obj


def observe_support(
    query: np.ndarray, points: np.ndarray, seed: int, p: SupportParams = SupportParams()
) -> tuple[tuple[np.ndarray, float] | None, np.ndarray | None]:
    """``support_of`` and ``object_points`` without refusing: (the support, the object's
    points), the support None where the crop shows none, the points None where there is no
    support or the click is on it."""
    try:
        support = support_of(query, points, seed, p)
    except InputError:
        return None, None
    try:
        return support, object_points(query, points, seed, p, support)
    except InputError:
        return support, None


def points_near(query: np.ndarray, points: np.ndarray, p: SupportParams = SupportParams()) -> np.ndarray:
    """The points within ``object_radius_m`` of the query: what a grasp aims at when the support
    test cannot tell the clicked object from the table."""
    return points[np.linalg.norm(points - query, axis=1) < p.object_radius_m]


def points_to_grasp(
    query: np.ndarray, points: np.ndarray, seed: int, p: SupportParams = SupportParams()
) -> np.ndarray:
    """What a grasp of the clicked object aims at: ``object_points``, or, for a click the support
    test refuses, ``points_near`` it. Only for callers whose clicks are known to be on an object
    (benchmark clicks come from object masks): a thin object the support test cannot tell from
    the table still gets grasped."""
    observed = observe_support(query, points, seed, p)[1]
    return observed if observed is not None else points_near(query, points, p)
