"""aria2mesh: object scans and meshes to simulation assets, the MANO simulation hand, HUG-Bench."""

__version__ = "0.1.0"
