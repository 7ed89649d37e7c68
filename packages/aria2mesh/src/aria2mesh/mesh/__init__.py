"""Mesh processing: loading and cleaning, watertightness, alignment, decomposition, TSDF."""
