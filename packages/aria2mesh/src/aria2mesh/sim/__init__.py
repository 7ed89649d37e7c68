"""Simulation: the MANO capsule hand, posing the canonical hand, rendering."""
