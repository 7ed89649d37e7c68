"""SceneRenderer: deformable meshes move in the picture, hidden groups vanish, labels follow."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

from aria2mesh.sim.render import SceneRenderer, intrinsics, look_at

XML = """<mujoco>
  <asset><mesh name="blob" vertex="{v}" face="{f}"/></asset>
  <worldbody>
    <geom type="plane" size="1 1 0.1"/>
    <body name="thing">
      <geom name="skin" type="mesh" mesh="blob" group="1" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
</mujoco>"""


def _scene(tmp_path: Path) -> tuple[Path, trimesh.Trimesh]:
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=0.03)
    mesh.apply_translation([0.0, 0.0, 0.05])
    fmt = lambda a: " ".join(f"{x:.6f}" for x in np.ravel(a))
    (tmp_path / "s.xml").write_text(
        XML.format(v=fmt(mesh.vertices), f=" ".join(map(str, mesh.faces.ravel())))
    )
    return tmp_path / "s.xml", mesh


def _centroid(mask: np.ndarray) -> np.ndarray:
    v, u = np.nonzero(mask)
    return np.array([u.mean(), v.mean()])


def test_moved_vertices_move_the_rendered_mesh(tmp_path: Path) -> None:
    xml, mesh = _scene(tmp_path)
    r = SceneRenderer(xml, 160, 120, object_bodies=["thing"])
    K = intrinsics(160, 120, 60.0)
    T = look_at(np.array([0.0, -0.5, 0.4]), np.array([0.0, 0.0, 0.05]))
    try:
        before = r.render(K, T)
        assert (before.labels == 1).sum() > 50
        r.set_mesh_vertices("skin", mesh.vertices + np.array([0.1, 0.0, 0.0]))
        after = r.render(K, T)

        # The projection of the moved centre predicts where the blob went.
        def pixel(p: np.ndarray) -> np.ndarray:
            q = np.linalg.inv(T) @ np.r_[p, 1.0]
            return (K @ (q[:3] / q[2]))[:2]

        shift = pixel(np.array([0.1, 0.0, 0.05])) - pixel(np.array([0.0, 0.0, 0.05]))
        moved = _centroid(after.labels == 1) - _centroid(before.labels == 1)
        assert np.linalg.norm(moved - shift) < 2.0, (moved, shift)
        hidden = r.render(K, T, hidden_groups=(1,))
        blob = after.labels == 1
        assert not (hidden.labels == 1).any()
        assert (hidden.depth[blob] > after.depth[blob]).all()
    finally:
        r.close()
