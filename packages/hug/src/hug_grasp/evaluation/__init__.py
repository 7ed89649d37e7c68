"""Scoring predictions: HUG-Bench runs, comparisons, one frame's verification, and the
aria2mesh client."""
