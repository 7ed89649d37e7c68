"""Sessions for the HUG toolkit monorepo.

nox -s tests         pyright, then every package's tests plus the cross-package tests in tests/,
                     installed from the lock (constraints/lock.txt): what CI runs
nox -s tests_latest  the same tests on the newest versions the packages' ranges allow
nox -s lock          re-resolve the newest allowed versions and rewrite constraints/lock.txt
nox -s aria2mano     one package's tests (also aria2mesh, hug)
nox -s lint        ruff check and format check
nox -s typecheck   pyright (pyrightconfig.json: basic mode, stubs in typings/) on aria2mano, aria2mesh
                   and hug, installed from the lock
nox -s bench       benchmarks (results in out/benchmarks/, summarised in docs/benchmarks.md)
nox -s predict     the main job: the shipped model on the shipped frame (hug predict --rgbd
                   examples/frame.npz --click 112,98)
nox -s demo        export the canonical hand, draw it
"""

from __future__ import annotations

import shutil
import urllib.request
from functools import cache
from pathlib import Path

import nox
from nox.command import CommandFailed

# Every install holds torch at the CPU build (constraints/cpu.txt): an unpinned torch, or a
# torchvision pulled in by another package, would bring a multi-GB CUDA build and nvidia-* wheels.
CPU = "constraints/cpu.txt"
# Exact versions of everything the tests run against (written by `nox -s lock`).
LOCK = "constraints/lock.txt"
PACKAGES = ("aria2mano", "aria2mesh", "hug")
EXTRAS = {"aria2mano": "test,generate,aria", "aria2mesh": "test,envpool", "hug": "test"}
# The packaging test builds, checks and installs each package's wheel on its own.
TOOLS = ("build", "twine")
# The type checker, and SciPy's stub package (scipy's own .pyi files leave out cKDTree and ndimage;
# its version follows the locked scipy's). Stubs for modules that have none are in typings/.
TYPECHECK = ("pyright==1.1.414", "scipy-stubs==1.17.1.5")

nox.options.sessions = ["lint", "typecheck", "tests"]
nox.options.reuse_existing_virtualenvs = True


# Where the CPU builds of torch live on a user's machine (PyPI's Linux torch is a CUDA build).
TORCH_CPU_INDEX = "https://download.pytorch.org/whl/cpu"


@cache
def _torch_index() -> list[str]:
    """``--extra-index-url`` for PyTorch's CPU wheels when that index answers (a machine whose pip
    already finds the CPU build, e.g. through ``find-links``, needs none, and an unreachable index
    would only add timeouts)."""
    try:
        urllib.request.urlopen(f"{TORCH_CPU_INDEX}/torch/", timeout=5).close()
    except OSError:
        return []
    return ["--extra-index-url", TORCH_CPU_INDEX]


def _editable(package: str) -> list[str]:
    return ["-e", f"packages/{package}[{EXTRAS[package]}]"]


def install_packages(session: nox.Session, *packages: str, constraints: str = LOCK) -> None:
    """The packages (editable, with their test extras) under ``constraints``; for hug also the
    peer retargeter it compares with (its tests skip when it does not install)."""
    args: list[str] = []
    for package in packages:
        args += _editable(package)
    pins = [*_torch_index(), "-c", CPU] + ([] if constraints == CPU else ["-c", constraints])
    session.install(*pins, *args, *TOOLS)
    if "hug" in packages:
        try:
            session.install(*pins, "-e", "packages/hug[compare]")
        except CommandFailed:
            session.warn("dex_retargeting did not install: its comparison tests will skip")
    assert_cpu_only(session)


def assert_cpu_only(session: nox.Session) -> None:
    """Fail when any CUDA build of torch or any nvidia/CUDA wheel is in the environment."""
    session.run("python", "constraints/check_cpu.py", silent=False)


def _tests(session: nox.Session) -> None:
    paths = [f"packages/{p}/tests" for p in PACKAGES] + ["tests"]
    session.run("pytest", *paths, *session.posargs, env={"MUJOCO_GL": "egl"})


@nox.session
def tests(session: nox.Session) -> None:
    """The type check, then all package tests and the cross-package tests, slow ones included, on
    the locked versions."""
    install_packages(session, *PACKAGES)
    if shutil.which("node"):
        _typecheck(session)
    else:  # pyright runs on Node.js; without it pyright-python would fetch one from the internet
        session.warn("no Node.js on PATH: the type check is skipped (nox -s typecheck runs it)")
    _tests(session)


@nox.session
def tests_latest(session: nox.Session) -> None:
    """The same tests on the newest versions the packages' declared ranges allow (torch held at CPU)."""
    install_packages(session, *PACKAGES, constraints=CPU)
    _tests(session)


@nox.session(reuse_venv=False)
def lock(session: nox.Session) -> None:
    """Resolve the newest allowed versions in a fresh environment and write constraints/lock.txt."""
    install_packages(session, *PACKAGES, constraints=CPU)
    session.run("python", "constraints/write_lock.py", LOCK)


def _package_session(package: str) -> None:
    @nox.session(name=package)
    def run(session: nox.Session) -> None:
        install_packages(session, package)
        session.run("pytest", f"packages/{package}/tests", *session.posargs)

    run.__doc__ = f"The {package} package's own tests."


for _package in PACKAGES:
    _package_session(_package)


@nox.session
def lint(session: nox.Session) -> None:
    """ruff: lint rules and formatting."""
    session.install("ruff==0.17.7")
    session.run("ruff", "check", ".")
    session.run("ruff", "format", "--check", ".")


@nox.session
def typecheck(session: nox.Session) -> None:
    """pyright on aria2mano, aria2mesh and hug, with the packages and their dependencies installed
    from the lock so that their types are the ones the tests run against."""
    install_packages(session, *PACKAGES)
    _typecheck(session)


def _typecheck(session: nox.Session) -> None:
    session.install("-c", CPU, "-c", LOCK, *TYPECHECK)
    session.run("pyright", "-p", "pyrightconfig.json", *(f"packages/{p}/src" for p in PACKAGES))


@nox.session
def bench(session: nox.Session) -> None:
    """Benchmarks; each prints a table and writes out/benchmarks/<name>.{json,md}."""
    install_packages(session, *PACKAGES)
    session.run("python", "packages/aria2mano/benchmarks/bench_mano_layer.py", *session.posargs)
    session.run("python", "packages/aria2mano/benchmarks/bench_fitting.py", "--frames", "256")
    fitting = "packages/aria2mano/benchmarks/bench_fitting.py"
    session.run("python", fitting, "--frames", "256", "--noise-mm", "3", "--out", "out/benchmarks/noise3")
    env = {"MUJOCO_GL": "egl"}
    session.run("python", "packages/aria2mesh/benchmarks/bench_build.py", env=env)
    # Protocol rollouts: a canonical hand, its simulation hand and one built object.
    work = "out/benchmarks/work"
    session.run("aria2mano", "hand", "export", "-o", f"{work}/hand.npz")
    session.run("aria2mesh", "hand", "bake", f"{work}/hand.npz", "-o", f"{work}/sim_hand", env=env)
    session.run("aria2mesh", "objects", "synth", "-o", f"{work}/src", "--per-cell", "1", env=env)
    session.run("aria2mesh", "build", f"{work}/src/scene_000", "-o", f"{work}/assets", env=env)
    bench = f"{work}/bench"
    session.run(
        "aria2mesh", "bench", "build", f"{work}/assets", "--mano", f"{work}/hand.npz", "-o", bench, env=env
    )
    session.run(
        "python",
        "packages/aria2mesh/benchmarks/bench_rollouts.py",
        f"{work}/hand.npz",
        f"{work}/sim_hand",
        f"{work}/assets/scene_000/objects/can_small_00",
        "--bench",
        bench,
        "--grasps",
        "24",
        env=env,
    )
    session.run("python", "examples/synthetic_world/benchmark.py", env=env)
    # The tiny world's recordings through aria2mano into a dataset, then hug's loader on it.
    world = "out/benchmarks/work/synthetic_world"
    recs = sorted(str(p) for p in Path(world, "recordings").iterdir())
    pipe = "out/benchmarks/work/pipeline"
    session.run(
        "aria2mano", "process", *recs, "--work", pipe, "--prompts", f"{world}/prompts", "--workers", "2"
    )
    session.run("python", "packages/aria2mano/benchmarks/bench_stages.py", pipe)
    session.run("python", "packages/aria2mano/benchmarks/bench_depth_frame.py")
    session.run("python", "packages/aria2mano/benchmarks/bench_masks_frame.py")
    session.run("aria2mano", "approve", *sorted(str(p) for p in Path(pipe).iterdir()))
    dataset = "out/benchmarks/work/dataset"
    session.run("aria2mano", "export", pipe, "-o", dataset, "--workers", "2", "--shard-size", "16")
    session.run("python", "packages/hug/benchmarks/bench_loader.py", dataset)
    # The tiny dataset holds 53 entries: every config at batch 16 (the recipe's figures are at
    # each config's own batch on the synthetic pairs, docs/benchmarks.md).
    session.run("python", "packages/hug/benchmarks/bench_training.py", dataset, "--batch", "16")
    session.run("python", "packages/hug/benchmarks/bench_model.py", f"{work}/hand.npz")
    session.run("python", "packages/hug/benchmarks/bench_retarget.py")
    session.run("python", "packages/hug/benchmarks/bench_shipped.py")


@nox.session
def predict(session: nox.Session) -> None:
    """The headline: the shipped model's grasps for the object under pixel (112, 98) of the shipped
    frame, with the overlay and the 3-D view (out/predict/)."""
    install_packages(session, "hug")
    session.run("hug", "predict", "--rgbd", "examples/frame.npz", "--click", "112,98", "-o", "out/predict")
    session.log("open out/predict/overlay.png and view3d.png; scene.glb opens in any 3-D viewer")


@nox.session
def demo(session: nox.Session) -> None:
    """Export the canonical hand from the shipped surrogate and draw it in three poses."""
    install_packages(session, "aria2mano", "hug")
    session.run("aria2mano", "hand", "export", "-o", "out/demo/hand.npz")
    session.run("hug", "hand-info", "out/demo/hand.npz")
    session.run(
        "aria2mano",
        "hand",
        "show",
        "--pose",
        "flat",
        "--pose",
        "fist",
        "--pose",
        "pinch",
        "-o",
        "out/demo/hand.png",
    )
    session.log("open out/demo/hand.png")
