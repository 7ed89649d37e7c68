"""Rendering RGB, metric depth and per-object segmentation of a MuJoCo scene.

Cameras follow the project's convention (docs/conventions.md): OpenCV axes (x right, y down,
z forward), intrinsics K with pixel (0, 0) at the centre of the top-left pixel, and poses given
as T_world_camera. MuJoCo cameras look along -z with y up, so the rotation is flipped at this
boundary, and K becomes MuJoCo's focal/principal-pixel camera intrinsics.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from aria2mesh.errors import InputError, one_line

_CV_TO_GL = np.diag([1.0, -1.0, -1.0])


@dataclass(frozen=True)
class Frame:
    """One rendered view: rgb (H, W, 3) uint8; depth (H, W) float32 metres, 0 = nothing hit;
    labels (H, W) int32: 0 background or static geometry, k >= 1 the k-th object body."""

    rgb: np.ndarray
    depth: np.ndarray
    labels: np.ndarray


Z_UP = np.array([0.0, 0.0, 1.0])


def look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray = Z_UP) -> np.ndarray:
    """T_world_camera (OpenCV axes) of a camera at ``eye`` looking at ``target``."""
    z = target - eye
    z = z / np.linalg.norm(z)
    x = np.cross(z, up)
    x = x / np.linalg.norm(x)
    y = np.cross(z, x)
    t = np.eye(4)
    t[:3, :3] = np.stack([x, y, z], axis=1)
    t[:3, 3] = eye
    return t


def intrinsics(width: int, height: int, fovy_deg: float) -> np.ndarray:
    f = 0.5 * height / np.tan(np.deg2rad(fovy_deg) / 2)
    return np.array([[f, 0, (width - 1) / 2], [0, f, (height - 1) / 2], [0, 0, 1.0]])


def read_mjcf(path: Path) -> mujoco.MjSpec:
    """An MJCF file as MuJoCo reads it; an ``InputError`` naming the file when it cannot."""
    try:
        return mujoco.MjSpec.from_file(str(path))
    except ValueError as exc:  # MuJoCo reports unreadable and malformed files alike
        raise InputError(f"{path}: not an MJCF model MuJoCo can read ({one_line(exc)})") from None


class SceneRenderer:
    """Offscreen renderer of one model (an MJCF file or an MjSpec) with a movable pinhole camera.

    ``object_bodies`` names the bodies whose pixels get labels 1, 2, ... (default: every body
    with a free joint, in model order).
    """

    def __init__(
        self, model: Path | mujoco.MjSpec, width: int, height: int, object_bodies: list[str] | None = None
    ) -> None:
        spec = model if isinstance(model, mujoco.MjSpec) else read_mjcf(model)
        spec.visual.global_.offwidth = max(width, spec.visual.global_.offwidth)
        spec.visual.global_.offheight = max(height, spec.visual.global_.offheight)
        spec.worldbody.add_camera(
            name="_render",
            sensor_size=[width, height],
            resolution=[width, height],
            focal_pixel=[height, height],
        )
        try:
            self.model = spec.compile()
        except ValueError as exc:  # e.g. a mesh file it names is missing
            where = "the model" if isinstance(model, mujoco.MjSpec) else model
            raise InputError(f"{where}: MuJoCo cannot compile it ({one_line(exc)})") from None
        self.data = mujoco.MjData(self.model)
        mujoco.mj_forward(self.model, self.data)
        self.width, self.height = width, height
        self.camera = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, "_render")
        if object_bodies is None:
            free = [
                self.model.jnt_bodyid[j]
                for j in range(self.model.njnt)
                if self.model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE
            ]
            ids = list(dict.fromkeys(free))
        else:
            ids = [mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, n) for n in object_bodies]
        self.object_names = [mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_BODY, i) for i in ids]
        body_label = np.zeros(self.model.nbody, dtype=np.int32)
        body_label[ids] = np.arange(1, len(ids) + 1)
        self._geom_label = body_label[self.model.geom_bodyid]
        self._renderer = mujoco.Renderer(self.model, height, width)

    def set_camera(self, K: np.ndarray, T_world_camera: np.ndarray) -> None:
        m, c = self.model, self.camera
        m.cam_pos[c] = T_world_camera[:3, 3]
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, (T_world_camera[:3, :3] @ _CV_TO_GL).ravel())
        m.cam_quat[c] = quat
        # Focal lengths in pixels (sensor size = resolution, so a length unit is a pixel) and the
        # principal point as MuJoCo's offset from the image centre (measured, both axes reversed).
        m.cam_intrinsic[c] = [
            K[0, 0],
            K[1, 1],
            (self.width - 1) / 2 - K[0, 2],
            (self.height - 1) / 2 - K[1, 2],
        ]
        m.cam_sensorsize[c] = [self.width, self.height]
        m.cam_resolution[c] = [self.width, self.height]
        mujoco.mj_kinematics(m, self.data)
        mujoco.mj_camlight(m, self.data)

    def set_mesh_vertices(self, geom_name: str, vertices: np.ndarray) -> None:
        """Replace the vertices (V, 3), world frame, of the mesh drawn by a static visual geom.

        For deforming meshes (a skinned hand); the geom's body must sit at the world origin. The
        geom is moved there too, because MuJoCo stores meshes re-centred with the offset in the
        geom pose; the mesh keeps its
        faces, its per-vertex normals are recomputed, and the GPU copy is uploaded again."""
        g = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, geom_name)
        mesh = self.model.geom_dataid[g]
        m = self.model
        start, count = m.mesh_vertadr[mesh], m.mesh_vertnum[mesh]
        if vertices.shape != (count, 3):
            raise ValueError(f"{geom_name}: expected {count} vertices, got {vertices.shape}")
        if m.mesh_normalnum[mesh] != count:
            raise ValueError(f"{geom_name}: the mesh needs one normal per vertex")
        m.geom_pos[g], m.geom_quat[g] = 0.0, [1.0, 0.0, 0.0, 0.0]
        m.geom_sameframe[g] = 0  # else kinematics copies the body's (inertial) frame, not geom_pos
        m.geom_rbound[g] = 0.0  # no bounding-sphere culling: the mesh moves
        m.mesh_vert[start : start + count] = vertices
        faces = m.mesh_face[m.mesh_faceadr[mesh] : m.mesh_faceadr[mesh] + m.mesh_facenum[mesh]]
        tri = vertices[faces]
        face_n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        normals = np.zeros_like(vertices)
        for k in range(3):
            np.add.at(normals, faces[:, k], face_n)
        normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
        m.mesh_normal[m.mesh_normaladr[mesh] : m.mesh_normaladr[mesh] + count] = normals
        mujoco.mj_kinematics(m, self.data)
        gl = self._renderer._gl_context
        if gl is not None:
            gl.make_current()
        mujoco.mjr_uploadMesh(m, self._renderer._mjr_context, mesh)

    def render(self, K: np.ndarray, T_world_camera: np.ndarray, hidden_groups: tuple[int, ...] = ()) -> Frame:
        """RGB, depth and labels of one view; geoms in ``hidden_groups`` are not drawn."""
        self.set_camera(K, T_world_camera)
        option = mujoco.MjvOption()
        for group in hidden_groups:
            option.geomgroup[group] = 0
        r = self._renderer
        r.update_scene(self.data, camera=self.camera, scene_option=option)
        rgb = r.render().copy()
        r.enable_depth_rendering()
        r.update_scene(self.data, camera=self.camera, scene_option=option)
        depth = r.render().astype(np.float32)
        r.disable_depth_rendering()
        r.enable_segmentation_rendering()
        r.update_scene(self.data, camera=self.camera, scene_option=option)
        seg = r.render()
        r.disable_segmentation_rendering()
        geom = seg[..., 0]
        # int(): comparing an array with the pybind enum falls back to a per-element Python loop.
        hit = (geom >= 0) & (seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM))
        labels = np.where(hit, self._geom_label[np.clip(geom, 0, None)], 0).astype(np.int32)
        depth[~hit] = 0.0
        return Frame(rgb, depth, labels)

    def close(self) -> None:
        self._renderer.close()
