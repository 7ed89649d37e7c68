"""The whole value chain at its smallest size (examples/value_chain/run.sh, SIZE tiny): a
training world disjoint from the benchmark, its recordings through the pipeline into a dataset,
a few training steps validated on the benchmark, the model and the heuristic scored, the
pipeline oracle, the report. Slow: about 10-15 minutes on 2 cores (it reuses the session's world).
"""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from aria2mesh.io.scene_source import read_scene_source
from aria2mesh.mesh.compare import chamfer_m, surface
from aria2mesh.mesh.load import load_mesh

pytestmark = pytest.mark.slow
ROOT = Path(__file__).resolve().parents[1]


def _meshes(objects_dir: Path) -> dict:
    return {
        spec.name: load_mesh(spec.mesh)
        for scene in sorted(objects_dir.glob("*/scene.json"))
        for spec in read_scene_source(scene.parent).objects
    }


def test_the_recipe_runs_end_to_end(world: Path, tmp_path: Path) -> None:
    out = tmp_path / "chain"
    bin_dir = Path(sys.executable).parent
    env = {
        **os.environ,
        "PATH": f"{bin_dir}:{os.environ.get('PATH', '/usr/bin:/bin')}",
        "MUJOCO_GL": "egl",
        "WORLD": str(world),
        "STEPS": "20",
        "ABLATIONS": "",
        "BENCH_EVERY": "500",
        "WORKERS": "2",
    }
    done = subprocess.run(
        ["bash", str(ROOT / "examples/value_chain/run.sh"), str(out), "tiny"],
        env=env,
        capture_output=True,
        text=True,
        timeout=3600,
    )
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]

    # Disjoint by construction and by an independent measurement (other samples).
    train = json.loads((out / "train_world" / "world.json").read_text())
    assert train["role"] == "train"
    assert train["disjoint"]["nearest_chamfer_mm"] >= 2.0
    bench_meshes, train_meshes = _meshes(world / "objects"), _meshes(out / "train_world" / "objects")
    assert not set(bench_meshes) & set(train_meshes)
    bench_surfaces = [surface(m, seed=5) for m in bench_meshes.values()]
    for name, mesh in train_meshes.items():
        assert min(chamfer_m(b, surface(mesh, seed=9)) for b in bench_surfaces) >= 0.0017, name

    # Only training recordings (of training objects) reach the dataset.
    with open(out / "dataset" / "index.csv", newline="") as f:
        recordings = {r["recording"] for r in csv.DictReader(f)}
    assert recordings
    assert all("_train_" in r for r in recordings)

    # Trained, validated, scored, reported.
    assert (out / "run" / "best" / "model.safetensors").is_file()
    assert (out / "run" / "bench.csv").is_file()
    for name in (
        "model_val",
        "heuristic_val",
        "model_keep1_val",
        "heuristic_keep1_val",
        "oracle_true_val",
        "oracle_recovered_val",
    ):
        results = json.loads((out / "results" / name / "results.json").read_text())
        assert results["aggregates"]["all"]["grasps"] > 0, name
    report = (out / "results.md").read_text()
    assert "| heuristic |" in report
    assert "| model (best val checkpoint) |" in report
    assert (out / "plots" / "val_sr.png").is_file()
    assert (out / "results" / "model_val_k16" / "DIVERSITY.json").is_file()
