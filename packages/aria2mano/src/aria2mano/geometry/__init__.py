"""Geometry helpers: rotation representations."""
