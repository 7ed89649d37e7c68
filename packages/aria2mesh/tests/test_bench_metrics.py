"""Hand-object metrics and aggregates, against analytic answers."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from aria2mesh.bench.evaluate import aggregate, mean_se
from aria2mesh.bench.sdf import MeshSDF


def test_sdf_of_a_box_matches_the_analytic_distance() -> None:
    box = trimesh.creation.box([0.1, 0.06, 0.04])
    sdf = MeshSDF(box, pitch=0.001)
    rng = np.random.default_rng(0)
    half = np.array([0.05, 0.03, 0.02])
    pts = rng.uniform(-1, 1, size=(500, 3)) * (half + 0.025)  # inside the grid's 3 cm margin
    q = np.abs(pts) - half
    exact = np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(1), 0)
    assert np.abs(sdf(pts) - exact).max() < 1.5e-3
    assert sdf(np.array([[0.0, 0.0, 0.0]]))[0] == pytest.approx(-0.02, abs=1e-3)


def test_mean_and_standard_error() -> None:
    s = mean_se([1.0, 2.0, 3.0, 4.0])
    assert s["mean"] == 2.5
    assert s["se"] == pytest.approx(np.std([1, 2, 3, 4], ddof=1) / 2)
    assert mean_se([]) == {"mean": None, "se": None, "n": 0}


def test_aggregate_counts() -> None:
    rec = lambda o, ok, inter: {
        "object": o,
        "success": ok,
        "intersecting": inter,
        "contact_error_m": 0.01,
        "penetration_depth_m": 0.002 if inter else None,
        "miss_distance_m": None if inter else 0.004,
        "penetration_volume_pct": 1.0 * inter,
    }
    agg = aggregate(
        [rec("a", True, True), rec("a", False, False), rec("b", False, False), rec("b", False, True)]
    )
    assert agg["success_rate_pct"]["mean"] == 25.0
    assert agg["objects_with_success"] == 1
    assert agg["objects"] == 2
    assert agg["intersection_pct"]["mean"] == 50.0
    assert agg["penetration_depth_m"]["n"] == 2
    assert agg["miss_distance_m"]["n"] == 2


def test_strict_success_fails_deep_penetration() -> None:
    """A paper-protocol success whose hand sits deeper in the object than the protocol allows is
    a strict failure with its own stage; shallow contact and paper failures are unchanged."""
    from aria2mesh.bench.evaluate import strict_outcome
    from aria2mesh.bench.protocol import ProtocolParams

    params = ProtocolParams()
    deep, shallow = params.max_penetration_m + 0.005, params.max_penetration_m / 2
    assert strict_outcome(True, "success", deep, params) == {
        "strict_success": False,
        "strict_stage": "deep_penetration",
    }
    assert strict_outcome(True, "success", shallow, params) == {
        "strict_success": True,
        "strict_stage": "success",
    }
    assert strict_outcome(True, "success", None, params)["strict_success"]  # not intersecting
    assert strict_outcome(False, "drop", deep, params) == {"strict_success": False, "strict_stage": "drop"}
    base = {"object": "a", "success": True, "contact_error_m": 0.0}
    records = [
        {
            **base,
            "strict_success": False,
            "intersecting": True,
            "penetration_depth_m": deep,
            "miss_distance_m": None,
            "penetration_volume_pct": 30.0,
        },
        {
            **base,
            "strict_success": True,
            "intersecting": False,
            "penetration_depth_m": None,
            "miss_distance_m": 0.001,
            "penetration_volume_pct": 0.0,
        },
    ]
    agg = aggregate(records)
    assert agg["success_rate_pct"]["mean"] == 100.0
    assert agg["strict_success_rate_pct"]["mean"] == 50.0
