"""Simulation assets: per-object MJCF/URDF packages and tabletop scenes."""
