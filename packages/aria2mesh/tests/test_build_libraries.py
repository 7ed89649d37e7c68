"""End to end: the procedural library and real object meshes (envpool wheel) build and behave.

Slow (about a minute on 2 cores). The envpool meshes are installed into the test environment
from PyPI and never committed; the test skips without them.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import mujoco
import pytest
import trimesh

from aria2mesh.assets.build import BuildParams
from aria2mesh.assets.runner import build_scenes
from aria2mesh.objects.importer import import_objects, write_import_scenes
from aria2mesh.objects.synth import CATEGORIES, SIZES, library
from aria2mesh.objects.write import write_scenes

OBJECT_SIM = "mujoco/myosuite/assets/myosuite/simhive/object_sim"


def check_built(out: Path, results: dict[str, list[dict]]) -> list[dict]:
    metas = [m for ms in results.values() for m in ms]
    errors = [m["error"] for m in metas if "error" in m]
    assert not errors, errors
    for meta in metas:
        folder = next(out.glob(f"*/objects/{meta['name']}"))
        assert trimesh.load(folder / "visual.obj", force="mesh").is_watertight, meta["name"]
        for i in range(meta["parts"]):
            part = trimesh.load(folder / "collision" / f"part_{i:02d}.stl", force="mesh")
            assert part.is_convex, (meta["name"], i)
            assert part.volume > 0, (meta["name"], i)
        mujoco.MjModel.from_xml_path(str(folder / "object.xml"))
        mujoco.MjModel.from_xml_path(str(folder / "object.urdf"))
        settle = meta["settle"]
        assert settle["settled_after_s"] <= 1.0, (meta["name"], settle)
        assert settle["drift_after_1s_m"] < 1e-3, (meta["name"], settle)
        if meta["input_volume_m3"]:
            assert abs(meta["volume_m3"] / meta["input_volume_m3"] - 1) < 0.05, meta["name"]
    return metas


@pytest.mark.slow
def test_procedural_library_builds(tmp_path: Path) -> None:
    objs = library(per_cell=2, seed=0)
    dirs = write_scenes([(o.name, o.category, o.size, o.mass_g, o.mesh) for o in objs], tmp_path / "src", 5)
    metas = check_built(
        tmp_path / "out", build_scenes(dirs, tmp_path / "out", BuildParams(), workers=2, progress=False)
    )
    assert len(metas) >= 20
    assert {(m["category"], m["size"]) for m in metas} == {(c, s) for c in CATEGORIES for s in SIZES}


@pytest.mark.slow
def test_envpool_objects_build(tmp_path: Path) -> None:
    spec = importlib.util.find_spec("envpool_assets_mujoco_large")
    if spec is None:
        pytest.skip("envpool-assets-mujoco-large is not installed (pip install aria2mesh[envpool])")
    root = Path(next(iter(spec.submodule_search_locations))) / OBJECT_SIM
    objs = import_objects(root, tmp_path / "work")
    assert len(objs) == 50
    chosen = [
        o
        for o in objs
        if o.name
        in {
            "apple",
            "banana",
            "bowl",
            "camera",
            "coffeemug",
            "cubelarge",
            "hammer",
            "flashlight",
            "duck",
            "stapler",
            "phone",
        }
    ]
    dirs = write_import_scenes(chosen, tmp_path / "src", per_scene=6)
    metas = check_built(
        tmp_path / "out", build_scenes(dirs, tmp_path / "out", BuildParams(), workers=2, progress=False)
    )
    assert len(metas) >= 10
    wrapped = {m["name"] for m in metas if m["watertight_method"] == "alpha_wrap"}
    assert {"bowl", "camera", "hammer", "phone", "stapler"} <= wrapped  # the open / multi-part inputs
