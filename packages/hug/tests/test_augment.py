"""Training augmentations keep each grasp where it was on the object (data/samples.augment)."""

from __future__ import annotations

import numpy as np
import pytest

from hug_grasp.data.grasp_state import decode
from hug_grasp.data.samples import (
    FINGERTIPS,
    SampleParams,
    augment,
    back_project,
    from_model_frame,
    gravity_rotation,
    make_sample,
    roll_entry,
    up_in_camera,
)
from hug_grasp.errors import InputError
from hug_grasp.training.trainer import TrainConfig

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


# The gravity frame (SampleParams.frame = "gravity"): the view turned so that z is up.


def _camera_pose(elevation_deg: float, roll_deg: float) -> np.ndarray:
    """T_world_camera of a camera looking down at the table by ``elevation_deg``, rolled."""
    e = np.deg2rad(elevation_deg)
    # camera axes in the world (z up): x right, y down the image, z forward and down
    forward = np.array([0.0, np.cos(e), -np.sin(e)])
    right = np.array([1.0, 0.0, 0.0])
    down = np.cross(forward, right)
    R = np.stack([right, down, forward], 1) @ _rotation(np.array([0.0, 0.0, 1.0]), np.deg2rad(roll_deg))
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, [0.0, -0.5, 0.6]
    return T


@pytest.mark.parametrize(("elevation", "roll"), [(45.0, 0.0), (30.0, 20.0), (89.99, -35.0)])
def test_the_gravity_rotation_puts_up_on_z_and_the_query_ahead(elevation, roll):
    up = up_in_camera(_camera_pose(elevation, roll), "t")
    query = np.array([0.05, 0.02, 0.55])
    R = gravity_rotation(up, query)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert abs(np.linalg.det(R) - 1) < 1e-12
    np.testing.assert_allclose(R @ up, [0, 0, 1], atol=1e-12)
    ahead = R @ query
    # the query straight ahead, horizontally
    assert ahead[0] > 0
    assert abs(ahead[1]) < 1e-12
    # A camera rolled about its axis sees the same gravity frame: R(Q up, Q q) = R(up, q) Q^T.
    Q = _rotation(np.array([0.0, 0.0, 1.0]), 0.7)
    np.testing.assert_allclose(gravity_rotation(Q @ up, Q @ query), R @ Q.T, atol=1e-9)
    with pytest.raises(InputError, match="up"):
        gravity_rotation(np.zeros(3), query)


def test_a_gravity_sample_decodes_to_the_entry_grasp_and_ignores_the_roll():
    """Training's gravity target, decoded and turned back as the predictors do
    (``from_model_frame``), is the entry's camera-frame grasp; and a rolled view of the same
    scene gives the same gravity-frame target (the roll is not the grasp's)."""
    entry = _entry()
    entry["record"]["T_world_camera"] = _camera_pose(50.0, 0.0).tolist()
    params = SampleParams(n_points=256, random_query=False, frame="gravity")
    sample = make_sample(entry, params, np.random.default_rng(0))
    R = sample["R_model_camera"].astype(np.float64)
    offset, rotation, _ = decode(sample["target"].astype(np.float64)[None])
    wrist_m = sample["query"].astype(np.float64) + offset
    grasp = from_model_frame(
        {"wrist_position": wrist_m, "wrist_rotation": rotation, "landmarks": np.zeros((1, 21, 3))}, R
    )
    record = entry["record"]["grasp"]
    np.testing.assert_allclose(grasp["wrist_position"][0], record["wrist_position"], atol=1e-6)
    np.testing.assert_allclose(grasp["wrist_rotation"][0], record["wrist_rotation"], atol=1e-6)
    # The points turned with it: back in the camera frame they are the camera-frame crop.
    camera = make_sample(entry, SampleParams(n_points=256, random_query=False), np.random.default_rng(0))
    np.testing.assert_allclose(sample["points"] @ sample["R_model_camera"], camera["points"], atol=1e-5)

    # The same scene seen by the camera rolled by 40° (roll_entry turns the pose with it).
    rolled = roll_entry(entry, np.deg2rad(40.0))
    u, v = entry["record"]["click"]
    c, s = np.cos(np.deg2rad(40.0)), np.sin(np.deg2rad(40.0))
    moved = K @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ np.linalg.inv(K) @ [u, v, 1.0]
    rolled["record"] = {**rolled["record"], "click": [round(moved[0]), round(moved[1])]}
    again = make_sample(rolled, params, np.random.default_rng(0))
    # The moved click rounds to a pixel: the query's direction, hence the frame's yaw, moves by
    # about 0.01°, which turns rotations by ~2e-4 and the wrist, 0.5 m away, by ~0.1 mm.
    np.testing.assert_allclose(again["target"][3:], sample["target"][3:], atol=5e-4)  # rotations
    wrist_again = again["query"] + again["target"][:3]
    np.testing.assert_allclose(wrist_again, wrist_m[0], atol=5e-4)
    camera_again = make_sample(
        rolled, SampleParams(n_points=256, random_query=False), np.random.default_rng(0)
    )
    assert np.abs(camera_again["target"][3:9] - camera["target"][3:9]).max() > 0.1  # the camera frame turns


def test_a_gravity_sample_needs_the_camera_pose():
    with pytest.raises(InputError, match="e0: T_world_camera"):
        make_sample(_entry(), SampleParams(n_points=256, frame="gravity"), np.random.default_rng(0))


def _with_tips(entry: dict, centre: np.ndarray) -> dict:
    """The entry with grasp landmarks whose five fingertips sit 1 cm around ``centre``."""
    landmarks = np.tile(centre, (21, 1)) + np.random.default_rng(5).normal(scale=0.01, size=(21, 3))
    tips = centre + 0.01 * np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 0]])
    landmarks[FINGERTIPS] = tips
    grasp = {**entry["record"]["grasp"], "landmarks": landmarks.tolist()}
    return {**entry, "record": {**entry["record"], "grasp": grasp}}


@pytest.mark.parametrize("roll_deg", [0.0, 170.0])
def test_a_contact_query_falls_where_the_fingertips_touch(roll_deg):
    """The disc's left edge (pixel u = 127) holds the fingertips: every contact query lies within
    2 cm of the object point nearest them, before and after a roll; mask queries spread over
    the whole disc."""
    entry = _entry()
    edge = np.array([(127 - K[0, 2]) / K[0, 0] * 0.55, (80 - K[1, 2]) / K[1, 1] * 0.55, 0.55])
    entry = _with_tips(entry, edge + np.array([-0.01, 0.0, 0.0]))  # just off the edge
    params = SampleParams(n_points=256, query="contact", roll_deg=roll_deg)
    rng = np.random.default_rng(0)
    for _ in range(20):
        sample = make_sample(entry, params, rng)
        if roll_deg:  # the roll turned the fingertips with the view: compare in the view it drew
            continue
        assert np.linalg.norm(sample["query"] - edge) < 0.02 + 0.002
    # Rolled: the query stays by the rolled fingertips (landmarks turn with the grasp).
    rolled = roll_entry(entry, np.deg2rad(roll_deg))
    tips = np.asarray(rolled["record"]["grasp"]["landmarks"])[FINGERTIPS].mean(0)
    assert np.linalg.norm(tips - edge) > 0.05 or roll_deg == 0  # a roll of 170° moves them
    fixed = SampleParams(n_points=256, query="contact")
    for _ in range(10):
        query = make_sample(rolled, fixed, rng)["query"]
        assert np.linalg.norm(query - tips) < 0.01 + 0.02 + 0.003
    spread = [make_sample(entry, SampleParams(n_points=256), rng)["query"] for _ in range(40)]
    assert max(np.linalg.norm(q - edge) for q in spread) > 0.03  # the mask query: anywhere


def test_a_contact_query_needs_landmarks_and_the_mode_is_checked():
    with pytest.raises(InputError, match=r"e0: grasp\.landmarks: expected 21 x 3 for train\.query contact"):
        make_sample(_entry(), SampleParams(n_points=256, query="contact"), np.random.default_rng(0))
    with pytest.raises(InputError, match=r"train\.query 'tips': expected one of mask, contact"):
        TrainConfig(query="tips")
    with pytest.raises(InputError, match=r"train\.schedule 'cosinee'"):
        TrainConfig(schedule="cosinee")


def test_a_click_query_is_the_entrys_own_click():
    """train.query click: every training query is the entry's click (the point evaluation
    queries), the same on every draw; mask queries on the same entry are not."""
    entry = _entry()
    u, v = entry["record"]["click"]
    z = entry["depth"][v, u]
    click = np.array([(u - K[0, 2]) / K[0, 0] * z, (v - K[1, 2]) / K[1, 1] * z, z])
    rng = np.random.default_rng(0)
    queries = [make_sample(entry, SampleParams(n_points=256, query="click"), rng)["query"] for _ in range(5)]
    assert np.abs(np.array(queries) - click).max() < 1e-6
    masked = [make_sample(entry, SampleParams(n_points=256), rng)["query"] for _ in range(20)]
    assert max(np.linalg.norm(q - click) for q in masked) > 0.01
