"""``hug compare``: the paired difference of two bench results, checked against a known answer
and against the unpaired SRs it must agree with in the mean."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from hug_grasp.cli import main
from hug_grasp.evaluation.compare import compare
from hug_grasp.io.grasps import write_grasps


@pytest.fixture
def results_folder(bench_grasps):
    """A 'hug bench -o' folder: grasps naming their view and object, and their records."""

    def make(folder: Path, views: list[str], objects: list[str], success: list[bool]) -> Path:
        folder.mkdir()
        write_grasps(folder / "predicted.grasps.npz", bench_grasps(views, objects))
        records = [
            {"grasp": i, "success": s, "strict_success": s and i % 2 == 0} for i, s in enumerate(success)
        ]
        doc = {"format": "hug.bench_results", "grasps": records[::-1]}
        (folder / "results.json").write_text(json.dumps(doc))
        return folder

    return make


def test_paired_difference_known_answer(tmp_path: Path, results_folder) -> None:
    """A: two draws of one grasp on three pairs, B: one grasp each. Per pair A = 100, 50, 0 and
    B = 100, 100, 0, so B − A = 0, +50, 0: mean 16.7, SE 16.7, better on one, equal on two."""
    a = results_folder(
        tmp_path / "a", ["v0", "v0", "v1"] * 2, ["x", "y", "x"] * 2, [True, False, False, True, True, False]
    )
    b = results_folder(tmp_path / "b", ["v1", "v0", "v0"], ["x", "y", "x"], [False, True, True])
    r = compare(a, b)
    assert r["views"] == 3
    sr = r["success"]
    assert sr["a_pct"]["mean"] == pytest.approx(50.0)
    assert sr["b_pct"]["mean"] == pytest.approx(200 / 3)
    d = np.array([0.0, 50.0, 0.0])
    assert sr["b_minus_a_points"]["mean"] == pytest.approx(d.mean())
    assert sr["b_minus_a_points"]["se"] == pytest.approx(d.std(ddof=1) / np.sqrt(3))
    assert (sr["b_better"], sr["b_worse"], sr["equal"]) == (1, 0, 2)
    # The mean difference is the difference of the per-pair means, whatever the pairing.
    assert sr["b_minus_a_points"]["mean"] == pytest.approx(sr["b_pct"]["mean"] - sr["a_pct"]["mean"])
    # Compared with itself: no difference, every pair equal.
    same = compare(a, a)["strict_success"]
    assert same["b_minus_a_points"] == {"mean": 0.0, "se": 0.0}
    assert same["equal"] == 3


def test_cli_prints_and_writes_json(tmp_path: Path, results_folder) -> None:
    a = results_folder(tmp_path / "a", ["v0", "v1"], ["x", "x"], [False, True])
    b = results_folder(tmp_path / "b", ["v0", "v1"], ["x", "x"], [True, True])
    out = CliRunner().invoke(main, ["compare", str(a), str(b), "--json", str(tmp_path / "c.json")])
    assert out.exit_code == 0, out.output
    assert "B − A +50.0 ± 50.0 points over 2 views (B better on 1, worse on 0, equal on 1)" in out.output
    assert json.loads((tmp_path / "c.json").read_text())["success"]["b_better"] == 1


@pytest.mark.parametrize("problem", ["other_views", "missing"])
def test_bad_input_is_one_line_exit_2(tmp_path: Path, problem: str, results_folder) -> None:
    a = results_folder(tmp_path / "a", ["v0", "v1"], ["x", "x"], [False, True])
    if problem == "other_views":
        b = results_folder(tmp_path / "b", ["v0", "v2"], ["x", "x"], [True, True])
        expected = "score different views: 1 (view, object) pairs only in the first"
    else:
        b = tmp_path / "b"
        b.mkdir()
        expected = "predicted.grasps.npz: not found"
    out = CliRunner().invoke(main, ["compare", str(a), str(b)])
    assert out.exit_code == 2
    assert expected in out.output
    assert len(out.output.strip().splitlines()) == 1
    assert "Traceback" not in out.output
