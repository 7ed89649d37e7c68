"""Each package whole on its own: its sdist and wheel build and pass ``twine check``, the sdist
carries the tests and the licence, and the wheel installed *alone* into a fresh environment (only
its declared dependencies, at the locked versions, torch held at the CPU build) runs its smoke
commands without a traceback.

Slow: three fresh environments (about 1-2 minutes each with a warm pip cache); hug's ``sim`` runs
on the session's synthetic-world benchmark.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tarfile
import zipfile
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
IMPORT = {"aria2mano": "aria2mano", "aria2mesh": "aria2mesh", "hug": "hug_grasp"}
DIST = {"aria2mano": "aria2mano", "aria2mesh": "aria2mesh", "hug": "hug_grasp"}  # file-name form


def sh(*args: str | Path, cwd: Path | None = None, env: dict | None = None) -> str:
    out = subprocess.run(
        [str(a) for a in args], capture_output=True, text=True, cwd=cwd, env=env, timeout=1200
    )
    assert out.returncode == 0, f"{' '.join(map(str, args))}\n{out.stdout[-2000:]}\n{out.stderr[-3000:]}"
    assert "Traceback" not in out.stderr, out.stderr[-3000:]
    return out.stdout


@pytest.fixture(scope="module")
def artefacts(tmp_path_factory: pytest.TempPathFactory) -> Path:
    dist = tmp_path_factory.mktemp("dist")
    for package in IMPORT:
        sh(sys.executable, "-m", "build", "--sdist", "--wheel", "--outdir", dist, ROOT / "packages" / package)
    return dist


def test_six_artefacts_pass_twine_check(artefacts: Path) -> None:
    files = sorted(artefacts.iterdir())
    assert len([f for f in files if f.suffix == ".whl"]) == 3
    assert len([f for f in files if f.name.endswith(".tar.gz")]) == 3
    sh(sys.executable, "-m", "twine", "check", "--strict", *files)


@pytest.mark.parametrize("package", list(IMPORT))
def test_artefacts_are_complete(artefacts: Path, package: str) -> None:
    sdist = next(artefacts.glob(f"{DIST[package]}-*.tar.gz"))
    with tarfile.open(sdist) as tar:
        names = {n.split("/", 1)[1] for n in tar.getnames() if "/" in n}
    assert {"LICENSE", "README.md", "CHANGELOG.md", "tests/conftest.py"} <= names, sorted(names)[:20]
    wheel = next(artefacts.glob(f"{DIST[package]}-*.whl"))
    with zipfile.ZipFile(wheel) as whl:
        names = set(whl.namelist())
        metadata = next(whl.read(n).decode() for n in names if n.endswith(".dist-info/METADATA"))
    imp = IMPORT[package]
    assert {f"{imp}/py.typed", f"{imp}/__main__.py"} <= names
    assert (
        f"{imp}/cli.py" in names or f"{imp}/cli/__init__.py" in names
    )  # the command line, a module or a package
    assert any(n.endswith("/licenses/LICENSE") for n in names)
    assert "License-Expression: Apache-2.0" in metadata
    assert "Project-URL: Source" in metadata


def fresh_env(root: Path, wheel: Path) -> Path:
    """A new virtual environment with only ``wheel`` and its declared dependencies."""
    sh(sys.executable, "-m", "venv", root)
    pip = [root / "bin" / "python", "-m", "pip", "install", "-q"]
    sh(*pip, "-c", ROOT / "constraints" / "lock.txt", "-c", ROOT / "constraints" / "cpu.txt", wheel)
    return root / "bin"


def env_for(bin_dir: Path) -> dict:
    return {"PATH": f"{bin_dir}:/usr/bin:/bin", "HOME": os.environ.get("HOME", "/tmp")}


def test_aria2mano_alone(artefacts: Path, tmp_path: Path) -> None:
    bin_dir = fresh_env(tmp_path / "env", next(artefacts.glob("aria2mano-*.whl")))
    env = env_for(bin_dir)
    assert "Usage" in sh(bin_dir / "aria2mano", "--help", env=env)
    assert "Usage" in sh(bin_dir / "python", "-m", "aria2mano", "--help", env=env)
    sh(bin_dir / "aria2mano", "hand", "export", "-o", tmp_path / "hand.npz", env=env)
    sh(bin_dir / "aria2mano", "hand", "show", "--pose", "fist", "-o", tmp_path / "hand.png", env=env)
    assert (tmp_path / "hand.npz").stat().st_size > 0
    assert (tmp_path / "hand.png").stat().st_size > 0


def test_aria2mesh_alone(artefacts: Path, tmp_path: Path, world: Path) -> None:
    bin_dir = fresh_env(tmp_path / "env", next(artefacts.glob("aria2mesh-*.whl")))
    env = env_for(bin_dir)
    for group in ([], ["objects"], ["build"], ["bench"], ["render"]):
        assert "Usage" in sh(bin_dir / "aria2mesh", *group, "--help", env=env)
    assert "Usage" in sh(bin_dir / "python", "-m", "aria2mesh", "--help", env=env)
    sh(bin_dir / "aria2mesh", "hand", "info", world / "hand.npz", env=env)
    out = tmp_path / "eval"
    sh(
        bin_dir / "aria2mesh",
        "bench",
        "eval",
        "--bench",
        world / "bench",
        "--grasps",
        world / "bench" / "oracle.grasps.npz",
        "--split",
        "val",
        "-o",
        out,
        env=env,
    )
    assert (out / "results.json").is_file()
    assert (out / "report.md").is_file()


def test_hug_alone(artefacts: Path, tmp_path: Path, world: Path) -> None:
    bin_dir = fresh_env(tmp_path / "env", next(artefacts.glob("hug_grasp-*.whl")))
    env = env_for(bin_dir)
    assert "Usage" in sh(bin_dir / "hug", "--help", env=env)
    assert "Usage" in sh(bin_dir / "python", "-m", "hug_grasp", "--help", env=env)
    assert "flow transformer" in sh(bin_dir / "hug", "model-info", "--config", "small", env=env)
    assert "image encoder" in sh(bin_dir / "hug", "model-info", env=env)  # DINOv2 without timm
    for robot in ("ability", "wuji"):
        assert "tip" in sh(bin_dir / "hug", "robot-info", robot, env=env)
    # The README's headline, from the wheel alone: the shipped model is package data.
    frame = ROOT / "examples" / "frame.npz"
    out = tmp_path / "predict"
    said = sh(bin_dir / "hug", "predict", "--rgbd", frame, "--click", "112,98", "-o", out, env=env)
    assert "16 grasps" in said
    assert (out / "grasps.grasps.npz").is_file()
    assert (out / "view3d.png").is_file()
    bench = world / "bench"
    sh(
        bin_dir / "hug",
        "retarget",
        "--grasps",
        bench / "oracle.grasps.npz",
        "--robot-hand",
        "ability",
        "--mano",
        bench / "hand.npz",
        "-o",
        tmp_path / "ability.robot_grasps.npz",
        env=env,
    )
    # hug sim is scored by aria2mesh (hug-grasp[bench]); alone it says so in one line.
    sim = subprocess.run(
        [
            str(bin_dir / "hug"),
            "sim",
            "--bench",
            str(bench),
            "--robot-hand",
            "wuji",
            "--split",
            "val",
            "-o",
            str(tmp_path / "sim"),
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=1200,
    )
    assert sim.returncode == 2, sim.stderr[-3000:]
    assert "Traceback" not in sim.stderr, sim.stderr[-3000:]
    assert "hug-grasp[bench]" in sim.stderr, sim.stderr
    assert len(sim.stderr.strip().splitlines()) == 1, sim.stderr
    listed = sh(bin_dir / "python", "-m", "pip", "list", "--format=freeze", env=env).lower()
    assert "nvidia-" not in listed
    assert "timm" not in listed
    assert "aria2mesh" not in listed
