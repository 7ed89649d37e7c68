"""Shared fixtures of the cross-package tests: the CLIs, and the --tiny synthetic world."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
GENERATE = ROOT / "examples" / "synthetic_world" / "generate.py"


def run(*args: str, check: bool = True, timeout: float = 1800) -> subprocess.CompletedProcess[str]:
    bin_dir = Path(sys.executable).parent
    env = {"MUJOCO_GL": "egl", "PATH": f"{bin_dir}:/usr/bin:/bin"}
    out = subprocess.run(list(args), capture_output=True, text=True, timeout=timeout, env=env)
    if check:
        assert out.returncode == 0, out.stderr[-3000:]
    return out


@pytest.fixture(scope="session")
def world(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The --tiny synthetic world, made once per test session through the CLIs.

    HUG_TEST_WORLD names a folder to reuse (or create) across runs while developing."""
    reuse = os.environ.get("HUG_TEST_WORLD")
    root = Path(reuse) if reuse else tmp_path_factory.mktemp("world") / "w"
    run(sys.executable, str(GENERATE), "--tiny", "-o", str(root))  # resumes: finished steps are skipped
    return root


@pytest.fixture(scope="session")
def world_recordings(world: Path) -> list[tuple[Path, Path, dict]]:
    """(recording folder, ground-truth folder, gt.json) of every recording of the world."""
    doc = json.loads((world / "world.json").read_text())
    out = []
    for r in doc["recordings"]:
        gt = world / "_gt" / r
        out.append((world / "recordings" / r, gt, json.loads((gt / "gt.json").read_text())))
    return out


@pytest.fixture(scope="session")
def cli():
    """Run a command line (the packages' console scripts are on PATH); asserts exit 0 unless
    ``check=False``."""
    return run


def interrupt_when(
    args: list[str], ready: Callable[[], bool], sig: str, timeout: float = 300, *, group: bool = False
) -> int:
    """Start a command line, send it ``sig`` ("SIGINT": Ctrl-C, "SIGKILL": kill -9) as soon as
    ``ready()`` holds, and return its exit code. ``group``: the command runs in its own process
    group and the signal goes to all of it, as a terminal's Ctrl-C or Slurm's ``scancel`` does.

    The child gets SIGINT's default disposition back: a test run started in the background
    (``pytest ... &`` from a script) ignores SIGINT, its children inherit that, and Ctrl-C
    would then never reach the command under test."""
    bin_dir = Path(sys.executable).parent
    env = {"MUJOCO_GL": "egl", "PATH": f"{bin_dir}:/usr/bin:/bin"}
    process = subprocess.Popen(
        args,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=env,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
        start_new_session=group,
    )
    deadline = time.monotonic() + timeout
    while not ready() and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    if group:
        os.killpg(process.pid, getattr(signal, sig))
    else:
        process.send_signal(getattr(signal, sig))
    return process.wait(timeout=60)


@pytest.fixture(scope="session")
def interrupt():
    """``interrupt(args, ready, sig)``: run a command line and interrupt it once ``ready()``."""
    return interrupt_when


def _files_of(root: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(root)): p.read_bytes()
        for p in sorted(root.rglob("*"))
        if p.is_file() and not any(part.startswith(".") for part in p.relative_to(root).parts)
    }


@pytest.fixture(scope="session")
def files_of():
    """``files_of(root)``: every file under ``root`` that is not hidden (relative path -> bytes)."""
    return _files_of


@pytest.fixture(scope="session")
def generator() -> Path:
    return GENERATE


@pytest.fixture(scope="session")
def processed(world: Path, cli, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """The world's recordings processed, approved and exported: (work folder, dataset)."""
    root = tmp_path_factory.mktemp("pipeline")
    work, dataset = root / "work", root / "dataset"
    recs = sorted(str(p) for p in (world / "recordings").iterdir())
    run(
        "aria2mano",
        "process",
        *recs,
        "--work",
        str(work),
        "--prompts",
        str(world / "prompts"),
        "--workers",
        "2",
    )
    run("aria2mano", "approve", *[str(p) for p in sorted(work.iterdir())])
    run("aria2mano", "export", str(work), "-o", str(dataset), "--subsets", "20,40", "--shard-size", "10")
    return work, dataset
