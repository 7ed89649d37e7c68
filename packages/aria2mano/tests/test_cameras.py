"""Camera models: round trips, known answers, and Aria's own implementation as a peer."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from aria2mano.errors import InputError
from aria2mano.geometry.cameras import Camera, camera_from_json, pinhole_maps

GEN2_VRS = (
    Path(__file__).parents[3]
    / "../shared/reference/aria/gen2/aria_gen2_unit_test_sequence_with_bluetooth.vrs"
)
# Gen 2 factory slam-front-left at 512 x 512 (rounded), as a fixed example of real distortion.
SLAM = [
    245.06,
    254.09,
    259.13,
    0.0333,
    -0.0328,
    0.0416,
    -0.0509,
    0.0156,
    -0.0008,
    0.00016,
    0.00063,
    0.00071,
    0.0,
    -0.00091,
    -0.00005,
]


def fisheye() -> Camera:
    return Camera("slam-front-left", "fisheye624", np.array(SLAM), 512, 512, valid_radius=240.0)


def test_pinhole_known_answer() -> None:
    cam = Camera("c", "pinhole", np.array([500.0, 400.0, 320.0, 240.0]), 640, 480)
    uv, front = cam.project(np.array([[0.1, -0.2, 2.0], [0.0, 0.0, -1.0]]))
    assert np.allclose(uv[0], [320 + 25, 240 - 40])
    assert front.tolist() == [True, False]
    ray = cam.unproject(uv[0])
    assert np.allclose(ray, np.array([0.1, -0.2, 2.0]) / np.linalg.norm([0.1, -0.2, 2.0]))


def test_fisheye_round_trip_inside_valid_circle() -> None:
    cam = fisheye()
    rng = np.random.default_rng(0)
    uv = rng.uniform(0, 512, (5000, 2))
    uv = uv[cam.in_image(uv)]
    back, front = cam.project(cam.unproject(uv))
    assert front.all()
    assert np.abs(back - uv).max() < 1e-6


def test_fisheye_without_distortion_is_equidistant() -> None:
    params = np.zeros(15)
    params[:3] = [300.0, 256.0, 256.0]
    cam = Camera("c", "fisheye624", params, 512, 512)
    theta = np.deg2rad(50.0)
    uv, _ = cam.project(np.array([np.sin(theta), 0.0, np.cos(theta)]))
    assert np.allclose(uv, [256 + 300 * theta, 256])


def test_pinhole_maps_identity_for_a_pinhole_source() -> None:
    K = np.array([[300.0, 0, 99.5], [0, 300.0, 79.5], [0, 0, 1]])
    cam = Camera("c", "pinhole", np.array([300.0, 300.0, 99.5, 79.5]), 200, 160)
    mx, my, valid = pinhole_maps(cam, K, 200, 160)
    u, v = np.meshgrid(np.arange(200), np.arange(160))
    assert valid.all()
    assert np.allclose(mx, u, atol=1e-4)
    assert np.allclose(my, v, atol=1e-4)


def test_calibration_json_round_trip_and_errors() -> None:
    cam = fisheye()
    back = camera_from_json(cam.to_json(), "x.json")
    assert back.model == cam.model
    assert np.allclose(back.params, cam.params)
    assert back.valid_radius == 240.0
    doc = cam.to_json()
    doc["params"] = doc["params"][:4]
    with pytest.raises(InputError, match=r"x\.json: params: expected 15"):
        camera_from_json(doc, "x.json")
    doc = cam.to_json()
    doc["model"] = "kb3"
    with pytest.raises(InputError, match="model: expected one of pinhole, fisheye624"):
        camera_from_json(doc, "x.json")
    doc = cam.to_json()
    doc["T_device_camera"] = (2 * np.eye(4)).tolist()
    with pytest.raises(InputError, match="rigid"):
        camera_from_json(doc, "x.json")


def test_fisheye_matches_projectaria_tools() -> None:
    calibration = pytest.importorskip("projectaria_tools.core.data_provider")
    if not GEN2_VRS.exists():
        pytest.skip("reference Gen 2 recording not available")
    device = calibration.create_vrs_data_provider(str(GEN2_VRS)).get_device_calibration()
    rng = np.random.default_rng(1)
    for label in ("camera-rgb", "slam-front-left", "slam-front-right"):
        ref = device.get_camera_calib(label)
        cam = Camera(
            label,
            "fisheye624",
            np.array(ref.get_projection_params()),
            *ref.get_image_size(),
            valid_radius=float(ref.get_valid_radius()),
        )
        points = rng.normal(size=(300, 3))
        points[:, 2] = np.abs(points[:, 2]) + 0.7
        ours, _ = cam.project(points)
        theirs = np.array([ref.project_no_checks(p) for p in points])
        assert np.abs(ours - theirs).max() < 1e-6, label
        inside = cam.in_image(theirs)
        rays = cam.unproject(theirs[inside])
        ref_rays = np.array([ref.unproject_no_checks(p) for p in theirs[inside]])
        ref_rays /= np.linalg.norm(ref_rays, axis=1, keepdims=True)
        assert np.abs(rays - ref_rays).max() < 1e-6, label
