"""Training augmentations keep each grasp where it was on the object (data/samples.augment)."""

from __future__ import annotations

import numpy as np
import pytest

from hug_grasp.data.grasp_state import decode
from hug_grasp.data.samples import SampleParams, augment, back_project, make_sample, roll_entry

K = np.array([[210.0, 0.0, 110.0], [0.0, 205.0, 115.0], [0.0, 0.0, 1.0]])


def _rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    axis = axis / np.linalg.norm(axis)
    x = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * x + (1 - np.cos(angle)) * x @ x


def _entry() -> dict:
    """A table at 0.6 m with an off-centre disc-shaped object, and a grasp at its edge."""
    rng = np.random.default_rng(3)
    v, u = np.mgrid[0:224, 0:224]
    mask = (u - 150) ** 2 + (v - 80) ** 2 < 25**2
    depth = np.where(mask, 0.55, 0.6).astype(np.float32)
    image = rng.integers(0, 255, (224, 224, 3), dtype=np.uint8)
    grasp = {
        "wrist_position": [0.08, -0.06, 0.5],
        "wrist_rotation": _rotation(np.array([0.3, 1.0, 0.2]), 0.8).tolist(),
        "finger_rotations": np.tile(np.eye(3), (15, 1, 1)).tolist(),
    }
    record = {"K": K.tolist(), "grasp": grasp, "key": "e0", "click": [150, 80]}
    return {"record": record, "image": image, "depth": depth, "mask": mask}


def _object_points(entry: dict) -> np.ndarray:
    coords, index = back_project(entry["depth"], np.asarray(entry["record"]["K"]))
    return coords[:, entry["mask"].reshape(-1)[index]].T.astype(np.float64)


@pytest.mark.parametrize("degrees", [25.0, -140.0])
def test_a_rolled_entry_keeps_its_grasp_on_the_object(degrees):
    entry = _entry()
    angle = np.deg2rad(degrees)
    rolled = roll_entry(entry, angle)
    R = _rotation(np.array([0.0, 0.0, 1.0]), angle)

    # Every object pixel of the rolled view, turned back by R^-1, lands on the original object.
    back = _object_points(rolled) @ R  # rows: R^T x
    uv = (back @ K.T)[:, :2] / back[:, 2:]
    u, v = np.round(uv).astype(int).T
    assert entry["mask"][v, u].mean() > 0.99
    assert abs(rolled["mask"].sum() / entry["mask"].sum() - 1) < 0.03  # the disc stays whole

    # The grasp moves with the object: wrist relative to the object centroid turns by R.
    centre, centre_rolled = _object_points(entry).mean(0), _object_points(rolled).mean(0)
    wrist = np.asarray(entry["record"]["grasp"]["wrist_position"])
    wrist_rolled = np.asarray(rolled["record"]["grasp"]["wrist_position"])
    np.testing.assert_allclose(wrist_rolled - centre_rolled, R @ (wrist - centre), atol=2e-3)
    rotation_rolled = np.asarray(rolled["record"]["grasp"]["wrist_rotation"])
    np.testing.assert_allclose(
        rotation_rolled, R @ np.asarray(entry["record"]["grasp"]["wrist_rotation"]), atol=1e-12
    )
    assert rolled["record"]["grasp"]["finger_rotations"] == entry["record"]["grasp"]["finger_rotations"]
    # The original entry is untouched (entries are cached and shared across samples).
    assert entry["record"]["grasp"]["wrist_position"] == [0.08, -0.06, 0.5]


def test_a_rolled_sample_has_the_rolled_grasp_target():
    """The target is the rolled grasp about a query on the rolled object, so the encoder sees a
    consistent pair (never a grasp left behind by the view)."""
    entry = _entry()
    angle_bound = 90.0
    sample = make_sample(entry, SampleParams(n_points=256, roll_deg=angle_bound), np.random.default_rng(0))
    # The same draw as make_sample's first one: the roll angle.
    angle = np.deg2rad(np.random.default_rng(0).uniform(-angle_bound, angle_bound))
    R = _rotation(np.array([0.0, 0.0, 1.0]), angle)
    query = sample["query"].astype(np.float64)
    offset, rotations, _ = decode(sample["target"].astype(np.float64)[None])
    wrist_position, wrist_rotation = query + offset[0], rotations[0]
    grasp = entry["record"]["grasp"]
    np.testing.assert_allclose(wrist_position, R @ np.asarray(grasp["wrist_position"]), atol=1e-5)
    np.testing.assert_allclose(wrist_rotation, R @ np.asarray(grasp["wrist_rotation"]), atol=1e-5)
    # The query is an object point of the rolled view: turned back, it is on the original disc.
    u, v = np.round(K @ (R.T @ query) / (R.T @ query)[2])[:2].astype(int)
    assert entry["mask"][v, u]


def test_augmentations_off_change_nothing_and_draw_nothing():
    entry = _entry()
    rng = np.random.default_rng(7)
    state = rng.bit_generator.state
    assert augment(entry, SampleParams(), rng) is entry
    assert rng.bit_generator.state == state
    a = make_sample(entry, SampleParams(n_points=256), np.random.default_rng(1))
    b = make_sample(
        entry, SampleParams(n_points=256, roll_deg=0.0, colour_jitter=0.0), np.random.default_rng(1)
    )
    for name in a:
        np.testing.assert_array_equal(a[name], b[name])


def test_colour_jitter_scales_each_channel_within_its_bound():
    entry = _entry()
    jittered = augment(entry, SampleParams(colour_jitter=0.2), np.random.default_rng(5))
    original = entry["image"].astype(np.float64)
    unclipped = (original > 20) & (original < 200)
    for c in range(3):
        gain = jittered["image"][..., c][unclipped[..., c]] / original[..., c][unclipped[..., c]]
        assert 0.8 - 0.01 < np.median(gain) < 1.2 + 0.01
        assert np.std(gain) < 0.02  # one gain per channel, not per pixel
    assert not np.array_equal(jittered["image"], entry["image"])
    np.testing.assert_array_equal(jittered["depth"], entry["depth"])
