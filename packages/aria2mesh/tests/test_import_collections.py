"""``objects import`` on object collections in the layouts simulation object sets use: MJCF files
with a shared ``meshes/`` folder (``meshdir``, ``scale``, ``.msh``, posed visual and collision
geoms), URDFs with ``package://`` meshes, one description file, loose meshes; each object its
own, at its right size, names unique, a x1000 object warned about."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest
import trimesh
from click.testing import CliRunner

from aria2mesh.cli import main
from aria2mesh.errors import InputError
from aria2mesh.objects.importer import import_collection


def write_msh(path: Path, mesh: trimesh.Trimesh) -> None:
    """MuJoCo's legacy binary mesh: four int32 counts, float32 vertices, int32 faces."""
    v = np.asarray(mesh.vertices, np.float32)
    f = np.asarray(mesh.faces, np.int32)
    path.write_bytes(struct.pack("4i", len(v), 0, 0, len(f)) + v.tobytes() + f.tobytes())


def mjcf(body: str, assets: str, meshdir: str = "meshes") -> str:
    return (
        f'<mujoco><compiler meshdir="{meshdir}"/><asset>{assets}</asset>'
        f"<worldbody><body><freejoint/>{body}</body></worldbody></mujoco>"
    )


@pytest.fixture()
def collection(tmp_path: Path) -> Path:
    root = tmp_path / "objset"
    meshes = root / "meshes"
    meshes.mkdir(parents=True)
    # A bottle stored in millimetres (scale 0.001 makes it 0.20 m tall).
    trimesh.creation.cylinder(30.0, 200.0).export(meshes / "bottle.stl")
    (root / "bottle.xml").write_text(
        mjcf(
            '<geom type="mesh" mesh="bottle" contype="0" conaffinity="0"/>'
            '<geom type="mesh" mesh="bottle" name="bottle_collision"/>',
            '<mesh name="bottle" file="bottle.stl" scale="0.001 0.001 0.001"/>',
        )
    )
    # A mug: a body and a handle (.msh) posed beside it, visual geoms non-colliding, a box collider.
    trimesh.creation.cylinder(0.04, 0.10).export(meshes / "mug_body.obj")
    write_msh(meshes / "mug_handle.msh", trimesh.creation.box([0.02, 0.01, 0.06]))
    (root / "mug.xml").write_text(
        mjcf(
            '<geom type="mesh" mesh="mug_body" contype="0" conaffinity="0"/>'
            '<geom type="mesh" mesh="mug_handle" pos="0.05 0 0" contype="0" conaffinity="0"/>'
            '<geom type="box" size="0.05 0.04 0.05"/>',
            '<mesh name="mug_body" file="mug_body.obj"/><mesh name="mug_handle" file="mug_handle.msh"/>',
        )
    )
    # A lemon scaled x1000 by mistake: imports, but is warned about.
    trimesh.creation.icosphere(2, 0.03).export(meshes / "lemon.obj")
    (root / "lemon.xml").write_text(
        mjcf(
            '<geom type="mesh" mesh="lemon"/>', '<mesh name="lemon" file="lemon.obj" scale="1000 1000 1000"/>'
        )
    )
    # A URDF whose mesh is a package:// reference, scaled from centimetres, turned by its origin.
    trimesh.creation.box([8.0, 6.0, 3.0]).export(meshes / "box.stl")
    (root / "urdf").mkdir()
    (root / "urdf" / "box.urdf").write_text(
        '<robot name="box"><link name="base"><visual><origin xyz="0 0 0.1" rpy="0 0 1.5707963"/>'
        '<geometry><mesh filename="package://objset/meshes/box.stl" scale="0.01 0.01 0.01"/></geometry>'
        "</visual></link></robot>"
    )
    # One broken description: skipped with its reason, the others go on.
    (root / "broken.xml").write_text(
        mjcf('<geom type="mesh" mesh="nope"/>', '<mesh name="nope" file="nope.stl"/>')
    )
    return root


def test_an_mjcf_and_urdf_collection_imports_object_by_object(collection: Path, tmp_path: Path) -> None:
    result = import_collection(collection, tmp_path / "work")
    by_name = {o.name: o for o in result.objects}
    assert sorted(by_name) == ["bottle", "box", "lemon", "mug"]
    extents = {name: np.sort(trimesh.load(o.mesh, force="mesh").extents) for name, o in by_name.items()}
    assert extents["bottle"] == pytest.approx([0.06, 0.06, 0.20], abs=1e-3)  # scale applied, collider dropped
    mug = trimesh.load(by_name["mug"].mesh, force="mesh").bounds
    assert mug[:, 0] == pytest.approx([-0.04, 0.06], abs=1e-3)  # the handle's pos: it reaches x = 0.06
    assert extents["mug"] == pytest.approx([0.08, 0.10, 0.10], abs=1e-3)
    # two visual parts: merged, repaired
    assert by_name["mug"].repair
    assert not by_name["bottle"].repair
    box = trimesh.load(by_name["box"].mesh, force="mesh")
    assert box.extents == pytest.approx([0.06, 0.08, 0.03], abs=1e-3)  # turned 90 deg about z by rpy
    assert box.bounds[:, 2] == pytest.approx([0.085, 0.115], abs=1e-3)  # lifted by the origin's xyz
    assert by_name["bottle"].size == "large"
    assert by_name["box"].size == "small"
    assert any("lemon" in w and "largest extent" in w for w in result.warnings)
    assert not any(w.startswith(("bottle", "mug", "box")) for w in result.warnings)
    assert len(result.skipped) == 1
    assert "broken.xml: MuJoCo cannot load it" in result.skipped[0]


def test_one_file_loose_meshes_and_the_command(collection: Path, tmp_path: Path) -> None:
    only = import_collection(collection / "mug.xml", tmp_path / "w1").objects
    assert [o.name for o in only] == ["mug"]
    loose = tmp_path / "loose"
    loose.mkdir()
    trimesh.creation.box([0.05, 0.05, 0.05]).export(loose / "bottle.obj")
    trimesh.creation.box([0.05, 0.05, 0.08]).export(loose / "bottle.stl")
    trimesh.creation.box([0.01, 0.01, 0.01]).export(loose / "bottle_collision.stl")
    assert sorted(o.name for o in import_collection(loose, tmp_path / "w2").objects) == ["bottle", "bottle_1"]
    result = CliRunner().invoke(main, ["objects", "import", str(collection), "-o", str(tmp_path / "scenes")])
    assert result.exit_code == 0, result.output
    assert "imported 4 objects (1 skipped)" in result.output
    assert "warning: lemon" in result.output
    assert (tmp_path / "scenes" / "imported_000" / "scene.json").is_file()
    with pytest.raises(InputError, match="expected an MJCF model, a URDF or a mesh file"):
        import_collection(collection / "meshes" / "mug_handle.msh", tmp_path / "w3")
