"""Simulated execution of retargeted grasps on HUG-Bench objects (``hug sim``)."""
