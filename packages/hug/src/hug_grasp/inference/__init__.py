"""Prediction: RGB-D frames in, grasps out (``hug predict``, ``hug bench``)."""
