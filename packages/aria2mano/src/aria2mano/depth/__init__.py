"""Stereo depth from the two front cameras."""
