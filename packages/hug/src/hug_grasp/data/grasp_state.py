"""The grasp state the model learns and samples, defined once (docs/conventions.md §8).

A grasp of the canonical hand seen from a camera, relative to the query point q (camera frame,
metres), is the 99-vector

    state = [ t (3) | r_wrist (6) | r_1 ... r_15 (15 x 6) ],   t = wrist position - q,

with each rotation in the continuous 6D form (its matrix's first two columns, Zhou et al. 2019):
the wrist's in the camera frame, the fingers' local to their parents. ``GROUPS`` splits it into
the three tokens the flow transformer embeds.

NumPy here; ``hand/kinematics.decode_state`` is the differentiable torch twin used by the loss
and the torch predictor (a test checks the two agree).
"""

from __future__ import annotations

import numpy as np

GROUPS = (3, 6, 90)  # wrist translation, wrist rotation (6D), 15 finger rotations (6D)
STATE_DIM = sum(GROUPS)


def matrix_to_6d_np(m: np.ndarray) -> np.ndarray:
    """(..., 3, 3) -> (..., 6): the first two columns (NumPy; ``geometry/rotations.matrix_to_6d``
    is the torch one, the two kept equal by tests/test_numpy_engine.py)."""
    return np.concatenate([m[..., :, 0], m[..., :, 1]], -1)


def rotation_6d_to_matrix_np(d6: np.ndarray) -> np.ndarray:
    """(..., 6) -> (..., 3, 3) by Gram-Schmidt; any two non-parallel vectors decode to a rotation."""
    a, b = d6[..., :3], d6[..., 3:]
    x = a / np.maximum(np.linalg.norm(a, axis=-1, keepdims=True), 1e-12)
    y = b - (x * b).sum(-1, keepdims=True) * x
    y = y / np.maximum(np.linalg.norm(y, axis=-1, keepdims=True), 1e-12)
    return np.stack([x, y, np.cross(x, y)], -1)


def encode(wrist_position, wrist_rotation, finger_rotations, query: np.ndarray) -> np.ndarray:
    """(99,) float64 state of one camera-frame grasp: wrist position (3,), wrist rotation (3, 3),
    finger rotations (15, 3, 3), relative to ``query`` (3,)."""
    t = np.asarray(wrist_position, np.float64) - query
    wrist = matrix_to_6d_np(np.asarray(wrist_rotation, np.float64))
    fingers = matrix_to_6d_np(np.asarray(finger_rotations, np.float64)).reshape(90)
    return np.concatenate([t, wrist, fingers])


def decode(state: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(B, 99) states -> wrist translation from the query point (B, 3), wrist rotation
    (B, 3, 3) and finger rotations (B, 15, 3, 3)."""
    return (
        state[:, :3],
        rotation_6d_to_matrix_np(state[:, 3:9]),
        rotation_6d_to_matrix_np(state[:, 9:].reshape(-1, 15, 6)),
    )
