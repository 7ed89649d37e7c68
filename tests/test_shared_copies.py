"""Modules kept on purpose as copies in each package (the packages share files, never code) must
stay identical, apart from the package's own name."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SOURCES = {
    "aria2mano": ROOT / "packages/aria2mano/src/aria2mano",
    "aria2mesh": ROOT / "packages/aria2mesh/src/aria2mesh",
    "hug_grasp": ROOT / "packages/hug/src/hug_grasp",
}
# Copy -> the packages that hold it (aria2mano writes the canonical hand; the others read it).
COPIES = {
    "io/atomic.py": list(SOURCES),
    "paths.py": list(SOURCES),
    "cli_errors.py": list(SOURCES),
    "io/canonical_hand.py": ["aria2mesh", "hug_grasp"],
    "io/headers.py": list(SOURCES),
}

# Constants that name the same thing in two packages: "module:name" pairs that must be equal.
CONSTANT_COPIES = {
    "MANO joint order": ["aria2mano.hand.landmarks:MANO_JOINT_NAMES", "aria2mesh.sim.hand:JOINT_NAMES"]
}


def normalised(package: str, relative: str) -> str:
    return (SOURCES[package] / relative).read_text().replace(package, "<package>")


@pytest.mark.parametrize("relative", COPIES)
def test_copies_are_identical(relative: str) -> None:
    texts = {package: normalised(package, relative) for package in COPIES[relative]}
    first, reference = next(iter(texts.items()))
    differing = [package for package, text in texts.items() if text != reference]
    assert not differing, f"{relative} differs from {first}'s copy in {differing}"


def test_the_input_error_classes_are_identical() -> None:
    """Each package's ``errors.py`` holds its own exceptions, but ``InputError`` itself, whose
    ``param`` the copied ``cli_errors.by_flag`` reads, is the same class text in all three."""
    import importlib
    import inspect

    texts = {p: inspect.getsource(importlib.import_module(f"{p}.errors").InputError) for p in SOURCES}
    assert len(set(texts.values())) == 1, f"InputError differs between {sorted(texts)}"


@pytest.mark.parametrize("name", CONSTANT_COPIES)
def test_constant_copies_are_equal(name: str) -> None:
    import importlib

    values = [
        getattr(importlib.import_module(m), c) for m, c in (s.split(":") for s in CONSTANT_COPIES[name])
    ]
    assert all(tuple(v) == tuple(values[0]) for v in values), f"{name} differs: {CONSTANT_COPIES[name]}"


@pytest.mark.parametrize("package", list(SOURCES))
def test_atomic_writes_follow_the_umask_and_restore(package: str, tmp_path: Path) -> None:
    import importlib
    import os

    atomic = importlib.import_module(f"{package}.io.atomic")
    old = os.umask(0o022)
    try:
        path = atomic.write_json(tmp_path / "a.json", {"b": 1, "a": 2})
        assert path.read_text() == '{\n  "b": 1,\n  "a": 2\n}\n'
        assert (path.stat().st_mode & 0o777) == 0o644
        with atomic.atomic_dir(tmp_path / "folder") as tmp:
            (tmp / "x").write_text("1")
        assert ((tmp_path / "folder").stat().st_mode & 0o777) == 0o755
        with pytest.raises(RuntimeError), atomic.atomic_dir(tmp_path / "folder") as tmp:
            (tmp / "y").write_text("2")
            raise RuntimeError("interrupted")
        assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "folder"]  # nothing left over
        assert [p.name for p in (tmp_path / "folder").iterdir()] == ["x"]  # the old content kept
    finally:
        os.umask(old)


@pytest.mark.parametrize("package", list(SOURCES))
def test_a_failed_folder_swap_puts_the_old_folder_back(package: str, tmp_path: Path, monkeypatch) -> None:
    """``atomic_dir`` moves the old folder aside, then renames the new one into place: when that
    second rename fails, the old folder is back under its name and nothing is left over."""
    import importlib

    atomic = importlib.import_module(f"{package}.io.atomic")
    (tmp_path / "folder").mkdir()
    (tmp_path / "folder" / "old.txt").write_text("kept")
    rename, calls = Path.rename, []

    def failing_second_rename(self: Path, target):
        calls.append(self)
        if len(calls) == 2:  # the new folder onto the old name
            raise OSError(28, "No space left on device", str(target))
        return rename(self, target)

    monkeypatch.setattr(Path, "rename", failing_second_rename)
    with pytest.raises(OSError), atomic.atomic_dir(tmp_path / "folder") as tmp:
        (tmp / "new.txt").write_text("new")
    monkeypatch.undo()
    assert len(calls) == 3  # aside, the failed swap, back
    assert [p.name for p in tmp_path.iterdir()] == ["folder"]
    assert [p.name for p in (tmp_path / "folder").iterdir()] == ["old.txt"]
