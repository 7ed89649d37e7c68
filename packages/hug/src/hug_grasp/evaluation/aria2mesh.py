"""The aria2mesh client: ``aria2mesh bench`` run as a subprocess (the packages share files and
commands, not code), for ``hug bench``, ``hug sim`` and the in-training validation."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

from hug_grasp.errors import InputError

ARIA2MESH_ENV = "HUG_ARIA2MESH"  # the aria2mesh executable, when it is not on PATH


def aria2mesh_command() -> str:
    """The ``aria2mesh`` executable: ``$HUG_ARIA2MESH``, else the one on PATH; an ``InputError``
    naming the extra to install when there is none."""
    named = os.environ.get(ARIA2MESH_ENV)
    if named:
        if not (Path(named).is_file() and os.access(named, os.X_OK)):
            raise InputError(f"${ARIA2MESH_ENV}={named}: not an executable (the aria2mesh command)")
        return named
    exe = shutil.which("aria2mesh")
    if not exe:
        raise InputError(
            f"aria2mesh: not found on PATH (pip install 'hug-grasp[bench]', or set ${ARIA2MESH_ENV})"
        )
    return exe


def run_aria2mesh(*args: str) -> None:
    """Run ``aria2mesh ARGS...``; its failure is an ``InputError`` with its last line."""
    done = subprocess.run([aria2mesh_command(), *args], capture_output=True, text=True)
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or ["(no message)"])[-1]
        raise InputError(f"aria2mesh {' '.join(args[:2])} failed (exit {done.returncode}): {last}")


def _aria2mesh_bench(command: str, out: Path, *args: str) -> dict:
    """Run ``aria2mesh bench <command> ... -o out`` and return its results.json ``all`` table."""
    run_aria2mesh("bench", command, *args, "-o", str(out))
    return json.loads((out / "results.json").read_text())["aggregates"].get("all", {})


def evaluate(bench: Path, grasps_file: Path, out: Path, split: str, workers: int = 1) -> dict:
    """Run ``aria2mesh bench eval`` (the protocol with the simulation hand) on a grasps file."""
    args = ["--bench", str(bench), "--grasps", str(grasps_file), "--split", split, "--workers", str(workers)]
    return _aria2mesh_bench("eval", out, *args)


def score(bench: Path, records_file: Path, out: Path) -> dict:
    """Run ``aria2mesh bench score`` on grasp outcomes simulated elsewhere (``hug sim``)."""
    return _aria2mesh_bench("score", out, "--bench", str(bench), "--records", str(records_file))
