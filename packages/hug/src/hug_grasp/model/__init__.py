"""The HUG grasp model, one idea per module."""
