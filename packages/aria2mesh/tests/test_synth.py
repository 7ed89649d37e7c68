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
        assert o.mesh.is_watertight and o.mesh.is_winding_consistent and o.mesh.volume > 0, o.name
        assert abs(o.mesh.bounds[0][2]) < 1e-9  # base on the table plane
        assert 20.0 <= o.mass_g <= 1500.0


def test_thin_slabs_exist() -> None:
    slabs = [make_object("prismatic", s, i, 0) for s in SIZES for i in range(3)]
    heights = [o.mesh.extents[2] for o in slabs if o.kind == "slab"]
    assert heights and min(heights) <= 0.012


def test_deterministic_in_seed() -> None:
    a, b, c = (make_object("amorphous", "medium", 0, s) for s in (3, 3, 4))
    np.testing.assert_array_equal(a.mesh.vertices, b.mesh.vertices)
    assert a.mesh.vertices.shape != c.mesh.vertices.shape or not np.allclose(a.mesh.vertices, c.mesh.vertices)
