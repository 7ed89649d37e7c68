"""Rotation encodings."""
