"""Paths named inside a file stay inside its folder (paths.contained, in each package's copy)."""

from __future__ import annotations

import importlib
from pathlib import Path

import pytest


@pytest.mark.parametrize("package", ["aria2mano", "aria2mesh", "hug_grasp"])
def test_a_path_from_a_file_stays_in_its_folder(package: str, tmp_path: Path) -> None:
    contained = importlib.import_module(f"{package}.paths").contained
    InputError = importlib.import_module(f"{package}.errors").InputError
    root = tmp_path / "bench"
    (root / "sub").mkdir(parents=True)
    (tmp_path / "outside").mkdir()
    (root / "out_link").symlink_to(tmp_path / "outside")
    (root / "in_link").symlink_to(root / "sub")

    assert contained(root, "sub/hand.npz", "f: hand") == root / "sub" / "hand.npz"
    assert contained(root, "in_link/x", "f: hand") == root / "in_link" / "x"  # a link that stays inside
    assert contained(root, "sub/../hand.npz", "f: hand") == root / "sub/../hand.npz"
    for relative, says in (
        ("../outside/x.json", "leaves"),
        ("out_link/x.json", "leaves"),
        (str(tmp_path / "outside" / "x.json"), "is absolute"),
        (None, "expected a relative path"),
        (["x"], "expected a relative path"),
        ("", "expected a relative path"),
    ):
        with pytest.raises(InputError, match=f"^f: hand: .*{says}"):
            contained(root, relative, "f: hand")
