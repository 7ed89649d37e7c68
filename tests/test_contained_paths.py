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


def test_both_readers_locate_a_bench_objects_asset_alike(tmp_path: Path) -> None:
    """aria2mesh's and hug's object_asset (each package reads bench.json itself): relative to the
    benchmark and kept inside it (--copy-assets), or absolute (benches built without it)."""
    from aria2mesh.bench.benchmark import object_asset as mesh_side
    from aria2mesh.errors import InputError as MeshError
    from hug_grasp.errors import InputError as HugError
    from hug_grasp.io.bench import object_asset as hug_side

    bench = tmp_path / "bench"
    (bench / "assets" / "s" / "objects" / "mug").mkdir(parents=True)
    for obj in (
        {"name": "mug", "asset": "assets/s/objects/mug"},
        {"name": "mug", "asset": str(tmp_path / "x")},
    ):
        assert mesh_side(bench, obj) == hug_side(bench, obj)
    assert mesh_side(bench, {"asset": "assets/s/objects/mug"}) == bench / "assets/s/objects/mug"
    for bad in ("../elsewhere/mug", None):
        with pytest.raises(MeshError, match="asset"):
            mesh_side(bench, {"name": "mug", "asset": bad})
        with pytest.raises(HugError, match="asset"):
            hug_side(bench, {"name": "mug", "asset": bad})
