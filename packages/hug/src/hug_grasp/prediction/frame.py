"""One RGB-D frame and a click -> K grasps of the clicked object, by any predictor.

``predict_frame`` cuts the model's view around the click (``io/rgbd_frame.model_view``), builds
the view's inputs (``data/samples.make_inputs``: the query point and the point crop, and ``up``:
the view's up direction, :func:`view_up`), checks the click is on an object (in the crop
``PERCEPTION``, whatever the predictor's), asks the predictor for K grasps and ranks them
(``prediction/ranking``).

A predictor is anything with
- ``sample_params``: the ``SampleParams`` of its inputs;
- ``sample_grasps(inputs, samples, steps, seed)``: camera-frame ``wrist_position`` (K, 3),
  ``wrist_rotation`` (K, 3, 3), ``finger_rotations`` (K, 15, 3, 3) and ``landmarks`` (K, 21, 3),
  float64 NumPy arrays, for one view's inputs;
- ``hand_checksum`` and ``side``: the canonical hand its grasps are of.
The model on NumPy (``numpy_predictor.py``) or on torch (``predictor.py``) and the heuristic
(``heuristic.py``) are.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from hug_grasp.data.samples import SampleParams, make_inputs
from hug_grasp.errors import InputError
from hug_grasp.io.grasps import Grasps
from hug_grasp.io.rgbd_frame import ModelView, RgbdFrame, model_view
from hug_grasp.perception.support import object_points, observe_support, points_near, support_of
from hug_grasp.prediction.ranking import GeometricScore, geometric_scores


class GraspPredictor(Protocol):
    hand_checksum: str
    side: str

    @property
    def sample_params(self) -> SampleParams: ...

    def sample_grasps(
        self, inputs: dict[str, np.ndarray], samples: int, steps: int = 50, seed: int = 0
    ) -> dict[str, np.ndarray]: ...


# The crop the support test, the clicked object's points and the ranking read, whatever crop the
# predictor's own inputs take: what counts as the table, the object and a good grasp must not
# change with a model's input size (a 15 cm crop of a large object shows no table at all).
PERCEPTION = SampleParams(n_points=4096, radius_m=0.3, random_query=False)


def view_inputs(view: ModelView, params: SampleParams, seed: int) -> dict[str, np.ndarray]:
    """The model inputs of ``view``: the query at its click, the point crop (one view, unbatched)."""
    try:
        return make_inputs(
            view.image, view.depth, view.K, view.click, params, rng=np.random.default_rng(seed), where="click"
        )
    except InputError as exc:  # named by ``where``: the click, a parameter of predict_frame
        raise InputError(str(exc), param="click") from None


@dataclass
class Prediction:
    grasps: Grasps  # camera frame, best first when ranked
    query_point: np.ndarray  # (3,) camera frame, metres
    click: tuple[int, int]  # source-image pixel
    scores: list[GeometricScore] | None
    timing_s: dict[str, float]
    # The support surface under the object, camera frame: (normal toward the camera, offset),
    # n·x − d the height above it; None when the crop shows none (``check_support`` off).
    support: tuple[np.ndarray, float] | None = None
    # The clicked object's observed points (P, 3), camera frame, off the support; None without it.
    object_points: np.ndarray | None = None


def view_up(frame: RgbdFrame, support: tuple[np.ndarray, float] | None) -> np.ndarray | None:
    """Up (against gravity) in the frame's camera frame: world z of its ``T_world_camera``, else
    the normal of the support under the click (toward the camera), else None."""
    if frame.T_world_camera is not None:
        return np.asarray(frame.T_world_camera, np.float64)[2, :3].astype(np.float32)
    if support is not None:
        return np.asarray(support[0], np.float64).astype(np.float32)
    return None


def predict_frame(
    predictor: GraspPredictor,
    frame: RgbdFrame,
    click: tuple[int, int],
    *,
    samples: int = 16,
    steps: int = 50,
    seed: int = 0,
    rank: bool = False,
    check_support: bool = True,
) -> Prediction:
    """K grasps of the object under ``click`` in ``frame``; ``rank`` sorts them by the geometric
    score against the observed depth (best first) instead of sampling order. A click on the
    support surface is an ``InputError`` (``perception/support.py``), whatever the method, unless
    ``check_support`` is off (benchmark clicks come from object masks)."""
    start = time.perf_counter()
    view = model_view(frame, click)
    inputs = view_inputs(view, predictor.sample_params, seed)
    params = predictor.sample_params
    same_crop = (params.n_points, params.radius_m) == (PERCEPTION.n_points, PERCEPTION.radius_m)
    seen = inputs if same_crop else view_inputs(view, PERCEPTION, seed)
    query, points = (seen[key].astype(np.float64) for key in ("query", "points"))
    # The support under the object, then the clicked object's observed points.
    if check_support:  # an InputError when there is no support or the click is on it
        support = support_of(query, points, seed)
        observed = object_points(query, points, seed, support=support)
    else:  # benchmark clicks: never refused; the object's points where the test finds them
        support, observed = observe_support(query, points, seed)
    up = view_up(frame, support)
    if up is not None:  # what a gravity-frame model turns its inputs by (data/samples.py)
        inputs["up"] = up
    prepared = time.perf_counter()
    out: dict[str, Any] = predictor.sample_grasps(inputs, samples, steps, seed)  # Grasps' array fields
    sampled = time.perf_counter()
    scores = None
    if rank:
        # benchmark clicks the support test cannot tell from the table: the points near them
        target = observed if observed is not None else points_near(query, points)
        scores = geometric_scores(out["landmarks"], frame.depth, frame.K, target)
        order = np.argsort([-s.score for s in scores], kind="stable")
        out = {k: v[order] for k, v in out.items()}
        scores = [scores[i] for i in order]
    name = frame.object_at(*click)
    grasps = Grasps(
        **out,
        frame="camera",
        hand_checksum=predictor.hand_checksum,
        side=predictor.side,
        T_world_camera=frame.T_world_camera if frame.T_world_camera is not None else np.eye(4),
        object_id=None if name is None else np.array([name] * samples),
        view_id=np.array([frame.path.stem] * samples),
        score=None if scores is None else np.array([s.score for s in scores]),
    )
    timing = {"prepare": prepared - start, "sample": sampled - prepared, "total": time.perf_counter() - start}
    return Prediction(grasps, query, click, scores, timing, support, observed)
