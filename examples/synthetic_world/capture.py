"""The synthetic Aria-like camera rig and how its images are rendered.

Rig (device frame = the left front camera, as on Aria; OpenCV axes): an RGB camera between two
grey front cameras 12 cm apart, each front camera turned 12° outward, all three pitched 10°
down. (Aria Gen 2 measures a 12.9 cm baseline with about 18° outward per camera; a smaller cant
keeps the stereo overlap wide.) The fisheye intrinsics are Gen 2's factory values rounded
and rescaled to the rendered size; the field of view is cut at 60° off-axis (``valid_radius``).

A fisheye image is rendered as a wider pinhole image and resampled through the camera model;
depth and labels are resampled by nearest neighbour, so they stay exact per pixel.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import mujoco
import numpy as np
from scene import HAND_GEOM, HAND_GROUP
from scipy.spatial.transform import Rotation

from aria2mano.geometry.cameras import Camera
from aria2mesh.sim.render import SceneRenderer

# Gen 2 factory calibration, rounded: f, cx, cy relative to the image width, then k0..k5, p0, p1,
# s0..s3 (camera-rgb at 2016 x 1512 and slam-front-left at 512 x 512).
_RGB_DISTORTION = (
    *(-0.0306, 0.0204, 0.121, -0.220, 0.134, -0.0290),
    *(-0.00092, 0.00014, 0.00053, 0.00067, -0.00046, 0.00018),
)
_SLAM_DISTORTION = (
    *(0.0333, -0.0328, 0.0416, -0.0509, 0.0156, -0.0008),
    *(0.00016, 0.00063, 0.00071, 0.0, -0.00091, -0.00005),
)
_FOCAL_PER_WIDTH = {"rgb": 878.2 / 2016, "gray": 245.1 / 512}
MAX_ANGLE_DEG = 60.0
BASELINE_M = 0.12
CANT_DEG = 12.0
PITCH_DEG = 10.0  # all three cameras look 10° below the head's forward axis


def _rigid(rotation: Rotation, translation: np.ndarray) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = rotation.as_matrix()
    t[:3, 3] = translation
    return t


def rig(model: str, rgb_size: tuple[int, int], gray_size: tuple[int, int]) -> dict[str, Camera]:
    """Cameras ``camera-rgb``, ``slam-front-left``, ``slam-front-right`` of one model."""
    # Head frame: origin between the front cameras; OpenCV axes, y down, so +yaw about y turns right.
    head = {
        "slam-front-left": _rigid(
            Rotation.from_euler("xy", [-PITCH_DEG, -CANT_DEG], degrees=True), [-BASELINE_M / 2, 0, 0]
        ),
        "slam-front-right": _rigid(
            Rotation.from_euler("xy", [-PITCH_DEG, CANT_DEG], degrees=True), [BASELINE_M / 2, 0, 0]
        ),
        "camera-rgb": _rigid(Rotation.from_euler("x", -PITCH_DEG, degrees=True), [0.0, 0.005, 0.0]),
    }
    T_left_head = np.linalg.inv(head["slam-front-left"])
    cams = {}
    for label, T_head_cam in head.items():
        kind = "rgb" if label == "camera-rgb" else "gray"
        width, height = rgb_size if kind == "rgb" else gray_size
        f = _FOCAL_PER_WIDTH[kind] * width
        cx, cy = (width - 1) / 2, (height - 1) / 2
        T = T_left_head @ T_head_cam
        if model == "pinhole":
            cams[label] = Camera(label, "pinhole", np.array([f, f, cx, cy]), width, height, T)
            continue
        dist = _RGB_DISTORTION if kind == "rgb" else _SLAM_DISTORTION
        params = np.array([f, cx, cy, *dist])
        cam = Camera(label, "fisheye624", params, width, height, T)
        edge = np.deg2rad(MAX_ANGLE_DEG)
        uv, _ = cam.project(np.array([np.sin(edge), 0.0, np.cos(edge)]))
        cams[label] = Camera(label, "fisheye624", params, width, height, T, float(uv[0] - cx))
    return cams


@dataclass(frozen=True)
class Shot:
    """One rendered frame as stored: image (H, W, 3) RGB or (H, W) gray uint8; depth (H, W)
    float32 metres along the optical axis, 0 = nothing or outside the valid circle; labels
    (H, W) uint8: 0 background/table, 1.. scene bodies in the renderer's order."""

    image: np.ndarray
    depth: np.ndarray
    labels: np.ndarray


class RigRenderer:
    """Renders any rig camera: pinhole directly, fisheye through a remap of a wider pinhole.

    One MuJoCo renderer per image size; ``object_bodies`` fixes the label order."""

    def __init__(self, model: mujoco.MjSpec, object_bodies: list[str], cameras: dict[str, Camera]) -> None:
        self.cameras = cameras
        self._maps: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = {}
        self._size: dict[str, tuple[int, int]] = {}
        for label, cam in cameras.items():
            if cam.model == "fisheye624":
                self._maps[label] = self._fisheye_map(cam)
                side = int(self._maps[label][0][0, 2]) * 2 + 1
                self._size[label] = (side, side)
            else:
                self._size[label] = (cam.width, cam.height)
        self.renderers = {
            size: SceneRenderer(model.copy(), *size, object_bodies=object_bodies)
            for size in set(self._size.values())
        }

    def set_hand(self, vertices: np.ndarray) -> None:
        for r in self.renderers.values():
            r.set_mesh_vertices(HAND_GEOM, vertices)

    def close(self) -> None:
        for r in self.renderers.values():
            r.close()

    @staticmethod
    def _fisheye_map(cam: Camera) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        f = 0.8 * cam.focal[0]  # a little under the fisheye's centre resolution
        half = int(np.ceil(f * np.tan(np.deg2rad(MAX_ANGLE_DEG + 2))))
        K = np.array([[f, 0, half], [0, f, half], [0, 0, 1.0]])
        u, v = np.meshgrid(np.arange(cam.width), np.arange(cam.height))
        uv = np.stack([u, v], -1).astype(np.float64)
        rays = cam.unproject(uv)
        inside = cam.in_image(uv) & (rays[..., 2] > 0.1)
        z = np.where(inside, rays[..., 2], 1.0)
        mx = (f * rays[..., 0] / z + half).astype(np.float32)
        my = (f * rays[..., 1] / z + half).astype(np.float32)
        return K, mx, my, inside

    def render(self, label: str, T_world_device: np.ndarray, hand_visible: bool) -> Shot:
        cam = self.cameras[label]
        renderer = self.renderers[self._size[label]]
        T_world_camera = T_world_device @ cam.T_device_camera
        hidden = () if hand_visible else (HAND_GROUP,)
        if cam.model == "pinhole":
            (fx, fy), (cx, cy) = cam.focal, cam.principal_point
            K = np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1.0]])
            frame = renderer.render(K, T_world_camera, hidden_groups=hidden)
            rgb, depth, labels = frame.rgb, frame.depth, frame.labels.astype(np.uint8)
        else:
            K, mx, my, inside = self._maps[label]
            frame = renderer.render(K, T_world_camera, hidden_groups=hidden)
            rgb = cv2.remap(frame.rgb, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)
            depth = cv2.remap(frame.depth, mx, my, cv2.INTER_NEAREST, borderMode=cv2.BORDER_CONSTANT)
            labels = cv2.remap(frame.labels.astype(np.uint8), mx, my, cv2.INTER_NEAREST)
            rgb[~inside], depth[~inside], labels[~inside] = 0, 0.0, 0
        image = rgb if label == "camera-rgb" else cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
        return Shot(image, depth, labels)
