"""hug: learn natural human grasps from egocentric data and execute them on robot hands."""

__version__ = "0.1.0"
