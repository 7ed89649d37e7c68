"""examples/value_chain/pairs_summary.py: the synthetic-pairs table and the data-scaling figure
from the results folders that pairs.sh leaves, each figure read from its own results.json."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _summary_module():
    spec = importlib.util.spec_from_file_location(
        "pairs_summary", ROOT / "examples/value_chain/pairs_summary.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _results(folder: Path, sr: float, se: float) -> None:
    folder.mkdir(parents=True)
    table = {
        "success_rate_pct": {"mean": sr, "se": se},
        "strict_success_rate_pct": {"mean": sr / 2, "se": se},
    }
    table |= {
        "contact_error_m": {"mean": 0.0123, "se": 0.001},
        "miss_distance_m": {"mean": 0.0456, "se": 0.002},
    }
    (folder / "results.json").write_text(json.dumps({"aggregates": {"all": table}}))


def test_table_and_scaling_rows_come_from_each_run(tmp_path: Path) -> None:
    out = tmp_path / "syn"
    srs = {"heuristic": 12.0, "rgb_only": 30.0, "rgb_only_10obj": 15.0, "rgb_only_20obj": 22.0}
    srs |= {"shape": 40.0, "shape_10obj": 25.0}  # a second config on the nested subsets
    for k, (name, sr) in enumerate(srs.items()):
        for split, shift in (("val", 0.0), ("test", 1.0)):
            _results(out / "results" / f"{name}_k10_{split}", sr + shift, 1.0 + k)
    _results(out / "results" / "rgb_only_verified_test", 55.0, 3.0)
    (out / "pairs").mkdir()
    subsets = [{"name": "10obj", "size": 100, "objects": 10, "grasps": 190},
               {"name": "20obj", "size": 210, "objects": 20, "grasps": 395},
               {"name": "all", "size": 600, "objects": 60, "grasps": 1180}]  # fmt: skip
    doc = {"counts": {"entries": 600, "objects": 60, "grasps": 1180}, "subsets": subsets}
    (out / "pairs" / "dataset.json").write_text(json.dumps(doc))
    (out / "pairs" / "index.csv").write_text("key,rank\n")
    (out / "world" / "bench").mkdir(parents=True)
    (out / "world" / "bench" / "bench.json").write_text("{}")
    _summary_module().main(out)
    text = (out / "summary.md").read_text()
    assert (
        "| rgb_only | test | 31.0 ± 2.0 | 15.5 ± 2.0 | 12.3 ± 1.0 | 45.6 ± 2.0 | 55.0 ± 3.0 | 27.5 ± 3.0 |"
        in text
    )
    assert "| heuristic | val | 12.0 ± 1.0 |" in text
    assert "| rgb_only_10obj | val" not in text
    rows = json.loads((out / "summary.json").read_text())["scaling"]
    assert [(r["config"], r["run"], r["grasps"]) for r in rows] == [
        ("rgb_only", "rgb_only_10obj", 190),
        ("rgb_only", "rgb_only_20obj", 395),
        ("rgb_only", "rgb_only", 1180),
        ("shape", "shape_10obj", 190),
        ("shape", "shape", 1180),
    ]
    assert [r["test"]["mean"] for r in rows] == [16.0, 23.0, 31.0, 26.0, 41.0]
    assert "| rgb_only_20obj | 20 | 395 | 22.0 ± 4.0 | 23.0 ± 4.0 |" in text
    assert "Data scaling (shape, per sample, K = 10):" in text
    assert (out / "scaling.png").stat().st_size > 5000
