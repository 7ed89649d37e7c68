"""Objects keep their appearance: a source mesh's own colours, else a colour seeded by name."""

from __future__ import annotations

import numpy as np
import trimesh

from aria2mesh.assets.appearance import Appearance, mesh_appearance, seeded_appearance
from aria2mesh.sim.dress import SURROUNDINGS_RANGES, Surroundings, cylindrical_uv


def test_mesh_colours_are_kept() -> None:
    box = trimesh.creation.box((0.05, 0.05, 0.05))
    box.visual.face_colors = np.tile([200, 40, 20, 255], (len(box.faces), 1))
    look = mesh_appearance(box, "brick")
    assert look.source == "mesh face colours"
    np.testing.assert_allclose(look.rgb, np.array([200, 40, 20]) / 255, atol=1e-6)
    ball = trimesh.creation.icosphere(2, 0.03)
    ball.visual.vertex_colors = np.tile([10, 120, 240, 255], (len(ball.vertices), 1))
    assert mesh_appearance(ball, "ball").source == "mesh vertex colours"


def test_plain_meshes_get_a_stable_seeded_colour() -> None:
    plain = trimesh.creation.box((0.05, 0.05, 0.05))
    a, b = mesh_appearance(plain, "can_small_00"), seeded_appearance("can_small_00")
    assert a == b
    assert a.source == "seeded"
    assert seeded_appearance("bar_medium_00").rgb != a.rgb
    assert Appearance.from_json(a.to_json()).rgb == tuple(round(c, 4) for c in a.rgb)


def test_surroundings_stay_in_their_ranges() -> None:
    draws = [Surroundings.sample(k) for k in range(200)]
    assert Surroundings.sample("scene_000") == Surroundings.sample("scene_000")
    for key in ("floor_grey", "head_ambient", "head_diffuse", "light_diffuse"):
        lo, hi = SURROUNDINGS_RANGES[key]
        values = np.array([getattr(d, key) for d in draws])
        assert lo <= values.min(), key
        assert values.max() <= hi, key
        assert values.std() > 0.1 * (hi - lo), key
    tilt = np.degrees(np.arccos([-d.light_dir[2] for d in draws]))
    assert tilt.max() <= SURROUNDINGS_RANGES["light_tilt_deg"][1] + 1e-6


def test_texture_coordinates_are_metric() -> None:
    """Around a 3 cm-radius cylinder the u coordinate spans its circumference in 4 cm units."""
    can = trimesh.creation.cylinder(0.03, 0.1, sections=64)
    can.apply_translation([0, 0, 0.05])
    uv = cylindrical_uv(can.vertices)
    assert abs(np.ptp(uv[:, 0]) - 2 * np.pi * 0.03 / 0.04) < 0.1
    assert abs(np.ptp(uv[:, 1]) - 0.1 / 0.04) < 1e-6
