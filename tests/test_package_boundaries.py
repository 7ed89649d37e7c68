"""The three packages meet only through files and CLIs: none imports another."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# Repository folder -> import name (hug's distribution and import names differ from the CLI: see
# packages/hug/README.md, "Names").
PACKAGES = {"aria2mano": "aria2mano", "aria2mesh": "aria2mesh", "hug": "hug_grasp"}


def imported_top_level_names(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
        elif (
            isinstance(node, ast.Call)
            and getattr(node.func, "attr", "") == "import_module"
            and node.args
            and isinstance(node.args[0], ast.Constant)
        ):
            names.add(str(node.args[0].value).split(".")[0])
    return names


@pytest.mark.parametrize("package", PACKAGES)
def test_no_cross_package_imports(package: str) -> None:
    files = sorted((ROOT / "packages" / package).rglob("*.py"))
    assert files, f"no sources found for {package}"
    others = set(PACKAGES.values()) - {PACKAGES[package]}
    offenders = {
        str(f.relative_to(ROOT)): sorted(imported_top_level_names(f) & others)
        for f in files
        if imported_top_level_names(f) & others
    }
    assert not offenders, f"{package} imports another package: {offenders}"


def test_detector_catches_an_import(tmp_path: Path) -> None:
    src = tmp_path / "x.py"
    src.write_text("import os\nfrom hug_grasp.io import canonical_hand\nimport aria2mesh.cli as c\n")
    assert imported_top_level_names(src) >= {"hug_grasp", "aria2mesh"}


@pytest.mark.parametrize("package", PACKAGES)
def test_package_has_its_own_metadata(package: str) -> None:
    base = ROOT / "packages" / package
    for name in ("pyproject.toml", "README.md", "CHANGELOG.md"):
        assert (base / name).is_file(), f"{package} lacks {name}"
    assert (base / "src" / PACKAGES[package] / "cli.py").is_file()


def test_nothing_points_outside_the_repository() -> None:
    """Docstrings, help texts and docs cite docs/ sections or the paper, never design notes that
    live outside the repository (only tests read ../shared, and skip without it)."""
    outside = ("DESIGN.md", "notes/", "../shared")
    offenders = []
    for path in sorted(ROOT.glob("packages/*/src/**/*.py")) + sorted(ROOT.glob("**/*.md")):
        if ".nox" in path.parts or "node_modules" in path.parts:
            continue
        text = path.read_text(errors="replace")
        offenders += [f"{path.relative_to(ROOT)}: {word}" for word in outside if word in text]
    assert not offenders, offenders
