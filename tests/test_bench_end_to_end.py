"""HUG-Bench end to end through the CLIs: assets -> bench -> oracle replay, offsets, controls.

The canonical hand comes from aria2mano's CLI (a file), everything else from aria2mesh's.
Slow: builds the 30-object procedural library (5 categories x 3 sizes x 2) and its benchmark.
"""

from __future__ import annotations

import itertools
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from aria2mesh.io.grasps import read_grasps, write_grasps


def cli(name: str, *args: str) -> subprocess.CompletedProcess[str]:
    exe = Path(sys.executable).parent / name
    out = subprocess.run(
        [str(exe) if exe.exists() else name, *args],
        capture_output=True,
        text=True,
        timeout=3000,
        env={"MUJOCO_GL": "egl", "PATH": str(exe.parent)},
    )
    assert out.returncode == 0, out.stderr[-2000:]
    return out


@pytest.fixture(scope="module")
def bench(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("bench")
    cli("aria2mano", "hand", "export", "-o", str(root / "hand.npz"))
    cli("aria2mesh", "objects", "synth", "-o", str(root / "src"), "--per-cell", "2")
    cli("aria2mesh", "build", str(root / "src"), "-o", str(root / "assets"), "--workers", "2")
    cli(
        "aria2mesh",
        "bench",
        "build",
        str(root / "assets"),
        "--mano",
        str(root / "hand.npz"),
        "-o",
        str(root / "bench"),
        "--workers",
        "2",
    )
    return root / "bench"


def results(folder: Path) -> dict:
    return json.loads((folder / "results.json").read_text())


@pytest.mark.slow
def test_bench_layout(bench: Path) -> None:
    doc = json.loads((bench / "bench.json").read_text())
    assert doc["format"] == "hug.bench"
    assert len(doc["objects"]) == 30
    assert {o["split"] for o in doc["objects"]} == {"val", "test"}
    for view in doc["views"]:
        frame = np.load(bench / view["file"])
        assert frame["depth"].dtype == np.float32
        assert frame["K"].shape == (3, 3)
        for name, (u, v) in view["clicks"].items():
            label = doc["objects"].index(next(o for o in doc["objects"] if o["name"] == name))
            assert frame["labels"][v, u] > 0, (name, label)
    oracle = read_grasps(bench / "oracle.grasps.npz")
    per_object = {n: int((oracle.object_id == n).sum()) for n in {o["name"] for o in doc["objects"]}}
    assert set(per_object.values()) == {10}  # 10 oracle grasps per object


@pytest.mark.slow
def test_oracle_replay(bench: Path, tmp_path: Path) -> None:
    cli("aria2mesh", "bench", "oracle", "--bench", str(bench), "-o", str(tmp_path / "a"), "--workers", "2")
    a = results(tmp_path / "a")
    agg = a["aggregates"]["all"]
    assert agg["success_rate_pct"]["mean"] >= 85.0
    assert agg["strict_success_rate_pct"]["mean"] <= agg["success_rate_pct"]["mean"]
    for r in a["grasps"]:  # strict successes are paper successes without deep penetration
        deep = (r["penetration_depth_m"] or 0.0) > a["protocol"].get("max_penetration_m", 0.01)
        assert r["strict_success"] == (r["success"] and not deep)
    assert (tmp_path / "a" / "report.md").is_file()
    assert (tmp_path / "a" / "sr_by_category_size.png").is_file()
    # Serial and parallel runs are identical.
    cli("aria2mesh", "bench", "oracle", "--bench", str(bench), "-o", str(tmp_path / "b"), "--workers", "1")
    assert results(tmp_path / "b")["grasps"] == a["grasps"]


@pytest.mark.slow
def test_a_bench_with_its_assets_moves_whole(bench: Path, tmp_path: Path) -> None:
    """--copy-assets: the scenes inside the benchmark, assets relative to it; moved to another
    folder (the original assets gone from its view), its oracle grasps score as the original's."""
    assets = bench.parent / "assets"
    cli("aria2mesh", "bench", "build", str(assets), "--mano", str(bench / "hand.npz"), "--grasps",
        str(bench / "oracle.grasps.npz"), "--copy-assets", "-o", str(tmp_path / "built"))  # fmt: skip
    doc = json.loads((tmp_path / "built" / "bench.json").read_text())
    assert all(
        o["asset"].startswith("assets/") and not Path(o["asset"]).is_absolute() for o in doc["objects"]
    )
    moved = tmp_path / "elsewhere" / "bench"
    moved.parent.mkdir()
    (tmp_path / "built").rename(moved)
    cli("aria2mesh", "bench", "oracle", "--bench", str(moved), "-o", str(tmp_path / "r"), "--workers", "2")
    cli("aria2mesh", "bench", "oracle", "--bench", str(bench), "-o", str(tmp_path / "o"), "--workers", "2")
    strip = lambda d: [{k: v for k, v in r.items() if k != "asset"} for r in results(d)["grasps"]]
    assert strip(tmp_path / "r") == strip(tmp_path / "o")


@pytest.mark.slow
def test_every_object_has_an_oracle_success(bench: Path) -> None:
    doc = json.loads((bench / "bench.json").read_text())
    missing = [o["name"] for o in doc["objects"] if doc["oracle"]["stats"][o["name"]]["passed"] == 0]
    assert not missing, missing


@pytest.mark.slow
def test_far_and_random_grasps_fail(bench: Path, tmp_path: Path) -> None:
    oracle = read_grasps(bench / "oracle.grasps.npz")
    doc = json.loads((bench / "bench.json").read_text())
    objects = {o["name"]: o for o in doc["objects"]}
    # Move every grasp horizontally away from its object's centre until the hand is 10 cm clear.
    away = np.zeros((len(oracle), 3))
    for k, name in enumerate(oracle.object_id):
        obj = objects[str(name)]
        centre = np.array(obj["T_world_object"])[:3, 3]
        extent = max(json.loads((Path(obj["asset"]) / "meta.json").read_text())["extents_m"])
        radial = oracle.wrist_position[k] - centre
        radial[2] = 0.0
        radial /= np.linalg.norm(radial) + 1e-12
        away[k] = radial * (extent + 0.10 + 0.10)  # object size + hand reach + 10 cm
    far = oracle.subset(np.arange(len(oracle)))
    far.wrist_position = oracle.wrist_position + away
    far.landmarks = oracle.landmarks + away[:, None]
    write_grasps(far, tmp_path / "far.grasps.npz")
    cli(
        "aria2mesh",
        "bench",
        "eval",
        "--bench",
        str(bench),
        "--grasps",
        str(tmp_path / "far.grasps.npz"),
        "-o",
        str(tmp_path / "far"),
        "--workers",
        "2",
    )
    assert results(tmp_path / "far")["aggregates"]["all"]["success_rate_pct"]["mean"] == 0.0
    rng = np.random.default_rng(0)
    rand = oracle.subset(np.arange(len(oracle)))
    rand.wrist_rotation = Rotation.random(len(oracle), random_state=3).as_matrix()
    rand.wrist_position = oracle.wrist_position + rng.normal(scale=0.03, size=(len(oracle), 3))
    write_grasps(rand, tmp_path / "rand.grasps.npz")
    cli(
        "aria2mesh",
        "bench",
        "eval",
        "--bench",
        str(bench),
        "--grasps",
        str(tmp_path / "rand.grasps.npz"),
        "-o",
        str(tmp_path / "rand"),
        "--workers",
        "2",
    )
    assert results(tmp_path / "rand")["aggregates"]["all"]["success_rate_pct"]["mean"] <= 10.0


@pytest.mark.slow
def test_offset_study(bench: Path, tmp_path: Path) -> None:
    """SR falls as the oracle grasps move off by δ. Three offsets (0, 3, 6 cm) carry both
    checks; the six this test ran before cost twice the rollouts of CI's time."""
    cli(
        "aria2mesh",
        "bench",
        "offset-study",
        "--bench",
        str(bench),
        "--deltas",
        "0,3,6",
        "-o",
        str(tmp_path / "off"),
        "--workers",
        "2",
    )
    study = json.loads((tmp_path / "off" / "offset_study.json").read_text())
    sr = [a["success_rate_pct"] for a in study["all"]]
    for prev, nxt in itertools.pairwise(sr):
        assert nxt["mean"] <= prev["mean"] + max(prev["se"], nxt["se"])
    small = study["by_size"]["small"]
    at3 = study["deltas_cm"].index(3.0)
    assert small[at3]["success_rate_pct"]["mean"] <= 0.5 * small[0]["success_rate_pct"]["mean"]
    assert (tmp_path / "off" / "offset_study.png").is_file()


@pytest.mark.slow
@pytest.mark.parametrize("problem", ["unknown_object", "nan", "not_rotation", "none"])
def test_bad_grasps_fail_cleanly(bench: Path, tmp_path: Path, problem: str) -> None:
    g = read_grasps(bench / "oracle.grasps.npz").subset(np.arange(0 if problem == "none" else 3))
    if problem == "unknown_object":
        g.object_id = np.array(["no_such_object"] * 3)
    elif problem == "none":  # N = 0: empty results would read as a score
        pass
    elif problem == "nan":
        g.wrist_position[0, 0] = np.nan
    else:
        g.wrist_rotation[1] *= 2.0
    path = write_grasps(g, tmp_path / "bad.grasps.npz")
    exe = Path(sys.executable).parent / "aria2mesh"
    out = subprocess.run(
        [
            str(exe),
            "bench",
            "eval",
            "--bench",
            str(bench),
            "--grasps",
            str(path),
            "-o",
            str(tmp_path / "out"),
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert out.returncode == 2, out.stderr
    assert out.stderr.startswith("error: "), out.stderr
    assert out.stderr.count("\n") == 1, out.stderr
    assert not (tmp_path / "out" / "results.json").exists()


def test_score_aggregates_outside_records_as_eval_does(world: Path, cli, tmp_path: Path) -> None:
    """bench score on the per-grasp records of an eval (the world's oracle replay) gives the
    same aggregates and stages; bad records are one-line errors naming the field."""
    done = json.loads((world / "oracle" / "results.json").read_text())
    records = {"format": "hug.grasp_records", "version": 1, "source": "oracle", "grasps": done["grasps"]}
    (tmp_path / "records.json").write_text(json.dumps(records))
    cli(
        "aria2mesh",
        "bench",
        "score",
        "--bench",
        str(world / "bench"),
        "--records",
        str(tmp_path / "records.json"),
        "-o",
        str(tmp_path / "scored"),
    )
    scored = json.loads((tmp_path / "scored" / "results.json").read_text())
    assert scored["aggregates"] == done["aggregates"]
    assert scored["stages"] == done["stages"]
    assert (tmp_path / "scored" / "report.md").is_file()
    bad = dict(records, grasps=[dict(done["grasps"][0], object="nope")])
    (tmp_path / "bad.json").write_text(json.dumps(bad))
    out = cli(
        "aria2mesh",
        "bench",
        "score",
        "--bench",
        str(world / "bench"),
        "--records",
        str(tmp_path / "bad.json"),
        "-o",
        str(tmp_path / "b"),
        check=False,
    )
    assert out.returncode == 2
    assert "grasps[0].object" in out.stderr
    assert not (tmp_path / "b").exists()
