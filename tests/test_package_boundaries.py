"""The three packages meet only through files and CLIs: none imports another; inside each,
imports run one way, down the layers (docs/architecture.md), and no module imports itself
back through others."""

from __future__ import annotations

import ast
import re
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
    src = base / "src" / PACKAGES[package]
    assert (src / "cli.py").is_file() or (src / "cli" / "__init__.py").is_file()


KEEP_A_CHANGELOG = ("Added", "Changed", "Deprecated", "Removed", "Fixed", "Security")


def changelog_problems(text: str) -> list[str]:
    """What in a CHANGELOG breaks the Keep-a-Changelog layout: one ``## [Unreleased]`` section
    first, released versions as ``## [x.y.z] - YYYY-MM-DD``, subsections only of its six kinds."""
    problems = []
    versions = [line for line in text.splitlines() if line.startswith("## ")]
    if versions[:1] != ["## [Unreleased]"] or versions.count("## [Unreleased]") != 1:
        problems.append(f"expected one '## [Unreleased]' section first, got {versions}")
    problems += [
        f"not a released version heading: {v!r}"
        for v in versions[1:]
        if not re.fullmatch(r"## \[\d+\.\d+\.\d+\] - \d{4}-\d{2}-\d{2}", v)
    ]
    problems += [
        f"not a Keep-a-Changelog kind: {line!r}"
        for line in text.splitlines()
        if line.startswith("### ") and line[4:] not in KEEP_A_CHANGELOG
    ]
    return problems


@pytest.mark.parametrize("package", PACKAGES)
def test_changelog_keeps_one_unreleased_section(package: str) -> None:
    assert changelog_problems((ROOT / "packages" / package / "CHANGELOG.md").read_text()) == []


def test_changelog_check_catches_a_second_unreleased_heading() -> None:
    good = "# Changelog\n\n## [Unreleased]\n\n### Added\n\n- x\n\n## [0.1.0] - 2026-12-01\n"
    assert changelog_problems(good) == []
    assert changelog_problems(good + "\n## 0.1.0 — unreleased (layout)\n")
    assert changelog_problems(good.replace("### Added", "### New"))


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


# Each package's subpackages (and top-level modules) from the bottom layer up: a module may
# import its own subpackage or a lower layer, never a higher one or one beside it.
LAYERS = {
    "aria2mano": [
        {"errors", "__init__"},
        {"cli_errors", "geometry", "paths"},
        {"io"},
        {"hand"},
        {"depth", "fitting"},
        {"pipeline"},
        {"review"},
        {"cli"},
        {"__main__"},
    ],
    "aria2mesh": [
        {"errors", "__init__"},
        {"cli_errors", "io", "paths"},
        {"mesh"},
        {"objects", "assets"},
        {"sim"},
        {"bench"},
        {"cli"},
        {"__main__"},
    ],
    "hug": [
        {"errors", "__init__", "weights"},
        {"cli_errors", "geometry", "paths"},
        {"data", "robots"},
        {"model"},
        {"io"},
        {"hand"},
        {"retarget"},
        {"perception"},
        {"drawing"},
        {"prediction"},
        {"evaluation"},
        {"training"},
        {"drivers"},
        {"execution"},
        {"sim"},
        {"api"},  # load_model / predict: what the predict command runs
        {"cli"},
        {"__main__", "train"},  # entry points: python -m hug_grasp, torchrun -m hug_grasp.train
    ],
}


def _module_imports(src: Path, package: str) -> dict[str, set[str]]:
    """Dotted module (relative to the package) -> package modules it imports, anywhere in it
    (function-level imports count: they are dependencies too)."""
    graph: dict[str, set[str]] = {}
    for f in sorted(src.rglob("*.py")):
        rel = f.relative_to(src).with_suffix("")
        name = ".".join(rel.parts[:-1] if rel.name == "__init__" else rel.parts) or "__init__"
        found = set()
        for node in ast.walk(ast.parse(f.read_text(), filename=str(f))):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                if node.module == package:  # from pkg import __version__ / a submodule
                    found |= {alias.name for alias in node.names}
                elif node.module.startswith(package + "."):
                    base = node.module[len(package) + 1 :]
                    found.add(base)
                    found |= {f"{base}.{a.name}" for a in node.names}  # from pkg.sub import module
            elif isinstance(node, ast.Import):
                found |= {a.name[len(package) + 1 :] for a in node.names if a.name.startswith(package + ".")}
        graph[name] = found
    return {m: {t for t in ts if t in graph or t.split(".")[0] in {"__version__"}} for m, ts in graph.items()}


def _layer(layers: list[set[str]], module: str) -> int:
    top = module.split(".")[0]
    top = "__init__" if top == "__version__" else top
    for k, members in enumerate(layers):
        if top in members:
            return k
    raise AssertionError(f"{module}: its subpackage {top!r} is in no layer of the test")


@pytest.mark.parametrize("package", PACKAGES)
def test_imports_run_down_the_layers(package: str) -> None:
    name = PACKAGES[package]
    graph = _module_imports(ROOT / "packages" / package / "src" / name, name)
    layers = LAYERS[package]
    upward = []
    for module, targets in graph.items():
        for target in targets:
            same = module.split(".")[0] == target.split(".")[0]
            if not same and _layer(layers, target) >= _layer(layers, module):
                upward.append(f"{module} -> {target}")
    assert not upward, f"{name}: imports against the layers: {sorted(upward)}"


def _find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of the module graph, as a path that returns to its start, or None."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done

    def visit(module: str, path: list[str]) -> list[str] | None:
        state[module] = 1
        for target in sorted(graph.get(module, ())):
            if target == module or target not in graph:
                continue
            if state.get(target) == 1:
                return [*path[path.index(target) :], target]
            if target not in state and (cycle := visit(target, [*path, target])):
                return cycle
        state[module] = 2
        return None

    for module in sorted(graph):
        if module not in state and (cycle := visit(module, [module])):
            return cycle
    return None


@pytest.mark.parametrize("package", PACKAGES)
def test_no_import_cycles(package: str) -> None:
    name = PACKAGES[package]
    cycle = _find_cycle(_module_imports(ROOT / "packages" / package / "src" / name, name))
    assert cycle is None, f"{name}: import cycle {' -> '.join(cycle)}"


def test_layer_check_catches_an_upward_import(tmp_path: Path) -> None:
    src = tmp_path / "pkg"
    (src / "io").mkdir(parents=True)
    (src / "cli.py").write_text("from pkg.io import files\n")
    (src / "io" / "__init__.py").write_text("")
    (src / "io" / "files.py").write_text("def f():\n    from pkg.cli import main\n")
    graph = _module_imports(src, "pkg")
    assert graph["io.files"] == {"cli"}
    assert graph["cli"] >= {"io.files"}
    layers = [{"io"}, {"cli"}]
    assert _layer(layers, "cli") > _layer(layers, "io.files")
    assert _find_cycle(graph) == ["cli", "io.files", "cli"]
    assert _find_cycle({"a": {"b"}, "b": set()}) is None
