"""Cameras that produce the RGB-D frames ``hug predict`` reads (``hug.rgbd_frame``, formats §9a).

- ``RealSenseCamera``: Intel RealSense through ``pyrealsense2``, depth aligned to colour, metres.
- ``ZedCamera``: Stereolabs ZED through ``pyzed`` (installed with the ZED SDK, not from PyPI).
- ``FrameFileCamera``: replays saved frames (an Aria recording's undistorted frames written by
  the pipeline, a HUG-Bench view, or earlier captures), so that the loop runs without hardware.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from hug_grasp.errors import InputError
from hug_grasp.io.npz import write_npz
from hug_grasp.io.rgbd_frame import read_rgbd_frame


def save_frame(path: str | os.PathLike[str], frame: dict, scene: str = "capture") -> Path:
    """Write a captured frame as ``hug.rgbd_frame`` v1 (atomically)."""
    header = {"format": "hug.rgbd_frame", "version": 1, "scene": scene, "clicks": {}}
    arrays = {
        "rgb": np.asarray(frame["rgb"], np.uint8),
        "depth": np.asarray(frame["depth"], np.float32),
        "K": np.asarray(frame["K"], np.float64),
        "T_world_camera": np.asarray(frame.get("T_world_camera", np.eye(4)), np.float64),
    }
    return write_npz(path, header, arrays)


class FrameFileCamera:
    def __init__(self, files: list[str | os.PathLike[str]]) -> None:
        if not files:
            raise InputError("camera: no frame files to replay")
        self.files, self.next = [Path(f) for f in files], 0

    def connect(self) -> None:
        for f in self.files:
            if not f.is_file():
                raise InputError(f"camera: {f} not found")

    def capture(self) -> dict:
        frame = read_rgbd_frame(self.files[self.next % len(self.files)])
        self.next += 1
        T = frame.T_world_camera if frame.T_world_camera is not None else np.eye(4)
        return {"rgb": frame.rgb, "depth": frame.depth, "K": frame.K, "T_world_camera": T}

    def stop(self) -> None:
        pass


class RealSenseCamera:
    pipeline: Any  # pyrealsense2's (untyped, imported on connect); None until then

    def __init__(self, width: int = 640, height: int = 480, fps: int = 30) -> None:
        self.size, self.fps, self.pipeline = (width, height), fps, None

    def connect(self) -> None:
        try:
            import pyrealsense2 as rs  # pyright: ignore[reportMissingImports]  # optional: the realsense extra
        except ImportError:
            raise InputError("realsense: needs pyrealsense2 (pip install 'hug-grasp[realsense]')") from None
        self.rs, self.pipeline = rs, rs.pipeline()
        config = rs.config()
        config.enable_stream(rs.stream.color, *self.size, rs.format.rgb8, self.fps)
        config.enable_stream(rs.stream.depth, *self.size, rs.format.z16, self.fps)
        try:
            profile = self.pipeline.start(config)
        except RuntimeError as exc:
            raise InputError(f"realsense: no camera started ({exc})") from None
        self.depth_scale = profile.get_device().first_depth_sensor().get_depth_scale()
        self.align = rs.align(rs.stream.color)

    def capture(self) -> dict:
        frames = self.align.process(self.pipeline.wait_for_frames())
        color, depth = frames.get_color_frame(), frames.get_depth_frame()
        i = color.profile.as_video_stream_profile().intrinsics
        K = np.array([[i.fx, 0, i.ppx], [0, i.fy, i.ppy], [0, 0, 1]])
        return {
            "rgb": np.asanyarray(color.get_data()).copy(),
            "K": K,
            "T_world_camera": np.eye(4),
            "depth": np.asanyarray(depth.get_data()).astype(np.float32) * self.depth_scale,
        }

    def stop(self) -> None:
        if self.pipeline is not None:
            self.pipeline.stop()
            self.pipeline = None


class ZedCamera:
    camera: Any  # pyzed's (untyped, imported on connect); None until then

    def __init__(self) -> None:
        self.camera = None

    def connect(self) -> None:
        try:
            import pyzed.sl as sl  # pyright: ignore[reportMissingImports]  # optional: the ZED SDK's
        except ImportError:
            raise InputError(
                "zed: needs the ZED SDK's pyzed (installed with the SDK, not from PyPI)"
            ) from None
        self.sl, self.camera = sl, sl.Camera()
        params = sl.InitParameters(depth_mode=sl.DEPTH_MODE.NEURAL, coordinate_units=sl.UNIT.METER)
        if self.camera.open(params) != sl.ERROR_CODE.SUCCESS:
            raise InputError("zed: no camera opened")

    def capture(self) -> dict:
        sl = self.sl
        image, depth = sl.Mat(), sl.Mat()
        if self.camera.grab() != sl.ERROR_CODE.SUCCESS:
            raise RuntimeError("zed: grab failed")
        self.camera.retrieve_image(image, sl.VIEW.LEFT)
        self.camera.retrieve_measure(depth, sl.MEASURE.DEPTH)
        c = self.camera.get_camera_information().camera_configuration.calibration_parameters.left_cam
        K = np.array([[c.fx, 0, c.cx], [0, c.fy, c.cy], [0, 0, 1]])
        d = np.nan_to_num(depth.get_data().astype(np.float32), nan=0.0, posinf=0.0, neginf=0.0)
        return {"rgb": image.get_data()[..., 2::-1].copy(), "depth": d, "K": K, "T_world_camera": np.eye(4)}

    def stop(self) -> None:
        if self.camera is not None:
            self.camera.close()
            self.camera = None
