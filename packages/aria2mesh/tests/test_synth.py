"""The procedural object library: coverage, sizes, validity, determinism."""

from __future__ import annotations

import numpy as np

from aria2mesh.objects.synth import CATEGORIES, SIZE_LIMITS_M, SIZES, library, make_object, size_bin


def test_covers_every_cell_with_valid_solids() -> None:
    objs = library(per_cell=2, seed=0)
    assert {(o.category, o.size) for o in objs} == {(c, s) for c in CATEGORIES for s in SIZES}
    assert len({o.kind for o in objs}) >= 12
    for o in objs:
        lo, hi = SIZE_LIMITS_M[o.size]
        assert lo < o.mesh.extents.max() <= hi, o.name
        assert size_bin(o.mesh.extents.max()) == o.size
        assert o.mesh.is_watertight, o.name
        assert o.mesh.is_winding_consistent, o.name
        assert o.mesh.volume > 0, o.name
        assert abs(o.mesh.bounds[0][2]) < 1e-9  # base on the table plane
        assert 20.0 <= o.mass_g <= 1500.0


def test_thin_slabs_exist() -> None:
    slabs = [make_object("prismatic", s, i, 0) for s in SIZES for i in range(3)]
    heights = [o.mesh.extents[2] for o in slabs if o.kind == "slab"]
    assert heights
    assert min(heights) <= 0.012


def test_deterministic_in_seed() -> None:
    a, b, c = (make_object("amorphous", "medium", 0, s) for s in (3, 3, 4))
    np.testing.assert_array_equal(a.mesh.vertices, b.mesh.vertices)
    assert a.mesh.vertices.shape != c.mesh.vertices.shape or not np.allclose(a.mesh.vertices, c.mesh.vertices)


def test_chamfer_known_answers() -> None:
    """A shape against itself (turned and moved) measures the sampling floor; two spheres whose
    radii differ by 3 mm, bases on the table, measure about 3 mm; unlike kinds centimetres."""
    import trimesh

    from aria2mesh.mesh.compare import chamfer_m, surface

    can = make_object("cylindrical", "small", 0, 0).mesh
    moved = can.copy()
    moved.apply_transform(trimesh.transformations.rotation_matrix(1.1, [0, 0, 1]))
    moved.apply_translation([0.3, -0.2, 0.0])
    assert chamfer_m(surface(can), surface(moved, seed=7)) < 0.0007
    small, large = trimesh.creation.icosphere(5, 0.040), trimesh.creation.icosphere(5, 0.043)
    assert 0.0025 < chamfer_m(surface(small), surface(large)) < 0.0040
    box = make_object("prismatic", "small", 0, 0).mesh
    assert chamfer_m(surface(can), surface(box)) > 0.005


def test_a_library_can_avoid_another() -> None:
    """The same seed would repeat the avoided library exactly; with --avoid every object is drawn
    again until it is at least min_chamfer_m from all of them, which a fresh measurement (other
    samples) confirms."""
    from aria2mesh.mesh.compare import chamfer_m, surface

    bench = library(per_cell=1, seed=0, limit=5)
    avoided = [surface(o.mesh) for o in bench]
    repeat = library(per_cell=1, seed=0, limit=5)
    assert min(chamfer_m(a, surface(o.mesh, seed=3)) for a, o in zip(avoided, repeat, strict=True)) < 0.0007
    train = library(1, 0, limit=5, avoid=avoided, min_chamfer_m=0.002, prefix="train_", stretch=0.2)
    assert [o.category for o in train] == [o.category for o in bench]
    for o in train:
        assert o.name.startswith("train_")
        assert o.nearest_avoided_m >= 0.002
        assert min(chamfer_m(a, surface(o.mesh, seed=11)) for a in avoided) >= 0.0017, o.name
