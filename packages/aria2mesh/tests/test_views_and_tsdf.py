"""Rendering (OpenCV cameras), TSDF reconstruction from masked views, and ICP with scale."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import trimesh
from scipy.spatial import cKDTree

from aria2mesh.assets.build import BuildParams
from aria2mesh.assets.runner import build_scenes
from aria2mesh.io.scene_source import read_scene_source, write_scene_source
from aria2mesh.mesh.icp import icp_similarity, umeyama
from aria2mesh.mesh.tsdf import backproject, load_view, reconstruct_object
from aria2mesh.objects.synth import make_object
from aria2mesh.sim.render import SceneRenderer, intrinsics, look_at
from aria2mesh.sim.views import render_views, ring_cameras


def chamfer(a: trimesh.Trimesh, b: trimesh.Trimesh, n: int = 6000) -> float:
    pa, pb = a.sample(n, seed=1), b.sample(n, seed=2)
    return float((cKDTree(pb).query(pa)[0].mean() + cKDTree(pa).query(pb)[0].mean()) / 2)


@pytest.fixture(scope="module")
def one_object_scene(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, trimesh.Trimesh]:
    """A built single-object scene (a bottle) and its true mesh in the world frame."""
    root = tmp_path_factory.mktemp("scene")
    obj = make_object("cylindrical", "medium", 0, seed=0)
    (root / "src" / "meshes").mkdir(parents=True)
    obj.mesh.export(root / "src" / "meshes" / "fruit.obj")
    write_scene_source(
        root / "src",
        "one",
        [
            {
                "name": "fruit",
                "category": "spheroidal",
                "size": "medium",
                "mass_g": obj.mass_g,
                "mesh": "meshes/fruit.obj",
            }
        ],
    )
    build_scenes([root / "src"], root / "out", BuildParams(sim_check=False), progress=False)
    scene = json.loads((root / "out" / "one" / "scene.json").read_text())
    true = trimesh.load(root / "out" / "one" / "objects" / "fruit" / "visual.obj", force="mesh")
    true.apply_transform(np.array(scene["objects"][0]["T_world_object"]))
    return root / "out" / "one", true


def test_depth_backprojects_onto_the_surface(one_object_scene: tuple[Path, trimesh.Trimesh]) -> None:
    scene_dir, true = one_object_scene
    renderer = SceneRenderer(scene_dir / "scene.xml", 320, 240)
    K = intrinsics(320, 240, 50.0)
    K[0, 0] *= 1.07
    K[0, 2] += 9.0  # an off-centre principal point and unequal focal lengths
    K[1, 2] -= 6.0
    frame = renderer.render(K, look_at(np.array([0.35, -0.3, 0.3]), np.array([0, 0, 0.05])))
    renderer.close()
    assert renderer.object_names == ["fruit"]
    assert (frame.labels == 1).sum() > 500
    from aria2mesh.mesh.tsdf import LoadedView

    view = LoadedView(
        frame.depth.astype(np.float64),
        frame.labels,
        K,
        look_at(np.array([0.35, -0.3, 0.3]), np.array([0, 0, 0.05])),
    )
    pts = backproject(view, view.mask == 1)
    dense = true.sample(200_000, seed=3)  # ~0.3 mm apart
    dist = cKDTree(dense).query(pts)[0]
    assert np.median(dist) < 1e-3
    assert np.percentile(dist, 95) < 3e-3


def test_tsdf_reconstruction_within_3mm(
    one_object_scene: tuple[Path, trimesh.Trimesh], tmp_path: Path
) -> None:
    scene_dir, true = one_object_scene
    cams = ring_cameras(6, 640, 480, distance=0.6, elevation_deg=45, target=(0, 0, 0.07))
    doc = render_views(scene_dir / "scene.xml", cams, tmp_path / "views", 640, 480)
    write_scene_source(
        tmp_path / "views",
        "rec",
        [{"name": "fruit_rec", "category": "spheroidal", "size": "medium", "mass_g": 300, "mask_id": 1}],
        views=doc["views"],
    )
    source = read_scene_source(tmp_path / "views")
    rec = reconstruct_object(source.views, 1, "fruit_rec")
    assert rec.is_watertight
    assert chamfer(rec, true) < 3e-3
    # The same through the build pipeline: a valid asset whose volume matches the true one.
    meta = build_scenes([tmp_path / "views"], tmp_path / "out", BuildParams(sim_check=False), progress=False)[
        "rec"
    ][0]
    assert "error" not in meta, meta
    assert abs(meta["volume_m3"] / true.volume - 1) < 0.1


def test_empty_mask_is_a_clear_error(one_object_scene: tuple[Path, trimesh.Trimesh], tmp_path: Path) -> None:
    scene_dir, _ = one_object_scene
    doc = render_views(scene_dir / "scene.xml", ring_cameras(2, 160, 120), tmp_path / "views", 160, 120)
    write_scene_source(
        tmp_path / "views",
        "rec",
        [{"name": "ghost", "category": "spheroidal", "size": "small", "mass_g": 50, "mask_id": 7}],
        views=doc["views"],
    )
    meta = build_scenes([tmp_path / "views"], tmp_path / "out", BuildParams(), progress=False)["rec"][0]
    assert "mask 7 is empty" in meta["error"]
    assert not (tmp_path / "out" / "rec" / "objects" / "ghost").exists()


def test_umeyama_recovers_a_similarity() -> None:
    rng = np.random.default_rng(0)
    src = rng.normal(size=(100, 3))
    r, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    r *= np.sign(np.linalg.det(r))
    dst = 1.3 * src @ r.T + np.array([0.1, -0.2, 0.3])
    s, r_est, t = umeyama(src, dst)
    assert s == pytest.approx(1.3)
    assert np.allclose(r_est, r)
    assert np.allclose(t, [0.1, -0.2, 0.3])


def test_icp_refines_scale_and_pose(one_object_scene: tuple[Path, trimesh.Trimesh], tmp_path: Path) -> None:
    scene_dir, true = one_object_scene
    doc = render_views(
        scene_dir / "scene.xml", ring_cameras(4, 320, 240, distance=0.45), tmp_path / "v", 320, 240
    )
    source_views = read_scene_source(_views_scene(tmp_path / "v", doc)).views
    observed = np.concatenate([backproject(load_view(v), load_view(v).mask == 1) for v in source_views])
    wrong = true.copy()
    wrong.apply_scale(1.08)
    wrong.apply_transform(trimesh.transformations.rotation_matrix(0.08, [0, 0, 1]))
    wrong.apply_translation([0.008, -0.006, 0.004])
    transform, rms = icp_similarity(wrong, observed)
    fixed = wrong.copy()
    fixed.apply_transform(transform)
    assert rms < 1.5e-3
    assert chamfer(fixed, true) < 1.5e-3 < chamfer(wrong, true)


def _views_scene(folder: Path, doc: dict) -> Path:
    write_scene_source(
        folder,
        "v",
        [{"name": "x", "category": "spheroidal", "size": "medium", "mass_g": 1, "mask_id": 1}],
        views=doc["views"],
    )
    return folder
