"""Grasps simulated on the object as one frame sees it: the completed shape of a seen cylinder
and box, and the verifier's simulation frame checked against the support clearance."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from hug_grasp.errors import InputError
from hug_grasp.execution.clearance import SupportClearance
from hug_grasp.execution.verify import GraspVerifier
from hug_grasp.io.robot_grasps import RobotGrasps
from hug_grasp.perception.observed_object import observe_object
from hug_grasp.robots.config import load_robot_hand


def camera_looking_at(target: np.ndarray, distance_m: float, elevation_deg: float) -> np.ndarray:
    """T_world_camera of a camera ``distance_m`` from ``target``, ``elevation_deg`` above the
    horizon on the world's -x side, its optical axis (+z) on the target."""
    e = np.radians(elevation_deg)
    eye = target + distance_m * np.array([-np.cos(e), 0.0, np.sin(e)])
    z = (target - eye) / np.linalg.norm(target - eye)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = np.stack([x, np.cross(z, x), z], 1), eye
    return T


def seen(points: np.ndarray, normals: np.ndarray, T_world_camera: np.ndarray) -> np.ndarray:
    """The surface samples facing the camera, in the camera frame."""
    facing = ((T_world_camera[:3, 3] - points) * normals).sum(1) > 0
    inverse = np.linalg.inv(T_world_camera)
    return points[facing] @ inverse[:3, :3].T + inverse[:3, 3]


def table_in_camera(T_world_camera: np.ndarray) -> tuple[np.ndarray, float]:
    """The world's z = 0 as a camera-frame plane (n, d), n toward the camera."""
    R, t = T_world_camera[:3, :3], T_world_camera[:3, 3]
    n = R.T @ [0.0, 0.0, 1.0]
    return n, float(n @ (R.T @ -t))


def cylinder_surface(radius_m: float, height_m: float, n: int = 4000):
    rng = np.random.default_rng(0)
    a, z = rng.uniform(0, 2 * np.pi, n), rng.uniform(0, height_m, n)
    side = np.c_[radius_m * np.cos(a), radius_m * np.sin(a), z]
    side_n = np.c_[np.cos(a), np.sin(a), np.zeros(n)]
    r, b = radius_m * np.sqrt(rng.uniform(0, 1, n // 2)), rng.uniform(0, 2 * np.pi, n // 2)
    top = np.c_[r * np.cos(b), r * np.sin(b), np.full(n // 2, height_m)]
    return np.r_[side, top], np.r_[side_n, np.tile([0.0, 0.0, 1.0], (n // 2, 1))]


def test_a_cylinder_seen_from_above_comes_back_whole_and_from_the_side_as_its_front() -> None:
    """A 3 cm-radius, 10 cm-tall cylinder. Seen from 45° above, its whole top is in view: the
    hull of the seen points and their shadows on the table is the cylinder (volume within 5 %,
    extent within 3 mm). Seen from the side (5°, its top hidden), it is the part of the
    cylinder in front of the chord between the two tangent lines from the camera: a circular
    segment of angle 2·acos(r / ρ), ρ the camera's horizontal distance to the axis, times the
    height."""
    r, h = 0.03, 0.10
    points, normals = cylinder_surface(r, h)
    T = camera_looking_at(np.array([0.0, 0.0, 0.05]), 0.5, 45.0)
    whole = observe_object(seen(points, normals, T), table_in_camera(T))
    assert whole.volume_m3 == pytest.approx(np.pi * r**2 * h, rel=0.05)
    v = whole.vertices_support
    assert v[:, 2].min() == pytest.approx(0.0, abs=1e-9)
    assert v[:, 2].max() == pytest.approx(h, abs=0.003)
    assert v[:, :2].max(0) - v[:, :2].min(0) == pytest.approx([2 * r, 2 * r], abs=0.003)
    T = camera_looking_at(np.array([0.0, 0.0, 0.05]), 0.5, 5.0)
    front = observe_object(seen(points, normals, T), table_in_camera(T))
    theta = 2 * np.arccos(r / np.linalg.norm(T[:2, 3]))
    assert front.volume_m3 == pytest.approx(r**2 / 2 * (theta - np.sin(theta)) * h, rel=0.05)


def test_too_few_points_are_a_clear_error() -> None:
    T = camera_looking_at(np.array([0.0, 0.0, 0.05]), 0.5, 45.0)
    points, normals = cylinder_surface(0.03, 0.10, n=8)
    with pytest.raises(InputError, match="expected at least 10 to estimate its shape"):
        observe_object(seen(points, normals, T), table_in_camera(T))


@pytest.mark.parametrize("name", ["ability", "wuji"])
def test_the_verifier_simulates_where_the_camera_sees_the_grasps(name: str) -> None:
    """Grasp poses given in the camera frame land in the verifier's simulation where they are
    relative to the support: each pose's planned depth below the simulated table equals its
    depth through the camera-frame support plane (``SupportClearance``), within the 1 mm the
    estimate settles on its table."""
    config = load_robot_hand(name)
    T_world_camera = camera_looking_at(np.array([0.0, 0.0, 0.05]), 0.5, 45.0)
    points, normals = cylinder_surface(0.03, 0.10)
    support = table_in_camera(T_world_camera)
    observed = observe_object(seen(points, normals, T_world_camera), support)
    rng = np.random.default_rng(0)
    T = np.repeat(np.eye(4)[None], 6, 0)  # world-frame poses around the cylinder, some below z = 0
    T[:, :3, :3] = Rotation.random(6, random_state=1).as_matrix()
    T[:, :3, 3] = np.c_[rng.uniform(-0.1, 0.1, (6, 2)), rng.uniform(-0.03, 0.15, 6)]
    q = config.lower + rng.uniform(0, 1, (6, len(config.joints))) * (config.upper - config.lower)
    in_camera = np.linalg.inv(T_world_camera) @ T
    grasps = RobotGrasps(
        config.name, config.joints, q, np.repeat(config.open[None], 6, 0), in_camera, in_camera,
        np.zeros((6, 5)), np.ones(6, bool), "camera", T_world_camera,
    )  # fmt: skip
    expected = SupportClearance(config).depths_m(grasps, *support)
    assert (expected > 0.005).sum() >= 2
    assert (expected == 0).sum() >= 1
    verifier = GraspVerifier(grasps, observed, config)
    depths = [verifier.sim.planned_table_penetration(verifier.grasps.T_robot[k], q[k]) for k in range(6)]
    assert depths == pytest.approx(expected, abs=0.001)
    assert verifier(0) in (True, False)
    assert list(verifier.outcomes) == [0]


def test_the_observed_object_files_are_a_closed_hull_of_the_right_mass() -> None:
    """The files `hug bench --verify` writes and `hug execute` simulates: the OBJ's triangles
    are wound outward (their signed volume is the hull's), and the MJCF compiles to one free
    body of density × volume."""
    import mujoco

    from hug_grasp.io.observed_bench import ObservedContact, entry_name, object_files

    T = camera_looking_at(np.array([0.0, 0.0, 0.05]), 0.5, 45.0)
    points, normals = cylinder_surface(0.03, 0.10)
    observed = observe_object(seen(points, normals, T), table_in_camera(T))
    files = object_files(
        "cyl", observed.vertices_support, observed.faces, ObservedContact(density_kg_m3=800.0)
    )
    lines = files["visual.obj"].decode().split("\n")
    v = np.array([[float(x) for x in line.split()[1:]] for line in lines if line.startswith("v ")])
    f = np.array([[int(x) - 1 for x in line.split()[1:]] for line in lines if line.startswith("f ")])
    signed = np.einsum("ij,ij->i", v[f[:, 0]], np.cross(v[f[:, 1]], v[f[:, 2]])).sum() / 6
    assert signed == pytest.approx(observed.volume_m3, rel=1e-6)
    spec = mujoco.MjSpec.from_string(files["object.xml"].decode(), assets={"visual.obj": files["visual.obj"]})
    model = spec.compile()
    assert model.nbody == 2
    assert model.body_mass[1] == pytest.approx(800.0 * observed.volume_m3, rel=1e-3)
    assert entry_name("d0_", "../a b/c") == "d0_.._a_b_c"  # a name from a file: one path component


def test_an_observed_benchmark_needs_the_source_benchmarks_hand(tmp_path) -> None:
    from hug_grasp.io.observed_bench import write_observed_bench

    (tmp_path / "bench").mkdir()
    (tmp_path / "bench" / "hand.npz").write_bytes(b"")
    with pytest.raises(InputError, match=r"sim_hand/hand\.json: not found"):
        write_observed_bench(tmp_path / "out", tmp_path / "bench", {"hand": "hand.npz", "protocol": {}}, [])
    assert not (tmp_path / "out").exists()
