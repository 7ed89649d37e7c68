"""aria2mesh: object scans and meshes to simulation assets, the MANO simulation hand, HUG-Bench."""

import os
import sys

__version__ = "0.1.0"

# MuJoCo picks its OpenGL backend when it is imported. Headless Linux needs EGL for offscreen
# rendering; elsewhere (macOS, Windows) MuJoCo refuses "egl", and a user's own choice always wins.
if sys.platform.startswith("linux") and "MUJOCO_GL" not in os.environ:
    os.environ["MUJOCO_GL"] = "egl"
