"""hug: learn natural human grasps from egocentric data and execute them on robot hands.

The Python API (``hug_grasp.api``) and each format's reader, loaded on first use (``import
hug_grasp`` itself stays light: the command line's start-up pays for nothing it does not run):

    import hug_grasp
    model = hug_grasp.load_model()
    pred = model.predict(rgb, depth, K, click=(112, 98), k=16)
    grasps = hug_grasp.read_grasps("hug_predict/frame/grasps.grasps.npz")
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

# name -> the module that defines it
_EXPORTS = {
    "load_model": "hug_grasp.api",
    "GraspModel": "hug_grasp.api",
    "GraspPrediction": "hug_grasp.api",
    "InputError": "hug_grasp.errors",
    "Grasps": "hug_grasp.io.grasps",
    "read_grasps": "hug_grasp.io.grasps",
    "write_grasps": "hug_grasp.io.grasps",
    "ManoParams": "hug_grasp.io.mano_params",
    "mano_params": "hug_grasp.io.mano_params",
    "read_mano_params": "hug_grasp.io.mano_params",
    "RgbdFrame": "hug_grasp.io.rgbd_frame",
    "read_rgbd_frame": "hug_grasp.io.rgbd_frame",
    "rgbd_frame": "hug_grasp.io.rgbd_frame",
    "CanonicalHand": "hug_grasp.io.canonical_hand",
    "load_canonical_hand": "hug_grasp.io.canonical_hand",
    "load_checkpoint": "hug_grasp.io.checkpoint",
    "RobotGrasps": "hug_grasp.io.robot_grasps",
    "read_robot_grasps": "hug_grasp.io.robot_grasps",
    "load_robot_hand": "hug_grasp.robots.config",
    "open_dataset": "hug_grasp.data.dataset",
}
__all__ = ["__version__", *_EXPORTS]


def __getattr__(name: str):
    if name not in _EXPORTS:
        raise AttributeError(f"module 'hug_grasp' has no attribute {name!r}")
    value = getattr(importlib.import_module(_EXPORTS[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
