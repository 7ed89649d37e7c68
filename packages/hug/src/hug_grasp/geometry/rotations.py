"""The 6D rotation encoding of the grasp state (docs/conventions.md §8).

6D = the first two *columns* of the rotation matrix, ``[R[:, 0], R[:, 1]]``, decoded by
Gram-Schmidt (Zhou et al. 2019), the same convention as the rest of the toolkit.
These are the torch forms (the loss, the torch engine); ``data/grasp_state.py`` holds the NumPy
twins, off torch for the NumPy engine (``tests/test_numpy_engine.py`` checks that they decode alike).
"""

from __future__ import annotations

import torch


def matrix_to_6d(m: torch.Tensor) -> torch.Tensor:
    """(..., 3, 3) -> (..., 6)."""
    return torch.cat([m[..., :, 0], m[..., :, 1]], -1)


def rotation_6d_to_matrix(d6: torch.Tensor) -> torch.Tensor:
    """(..., 6) -> (..., 3, 3); any two non-parallel vectors decode to a rotation."""
    a, b = d6[..., :3], d6[..., 3:]
    x = torch.nn.functional.normalize(a, dim=-1)
    y = torch.nn.functional.normalize(b - (x * b).sum(-1, keepdim=True) * x, dim=-1)
    z = torch.cross(x, y, dim=-1)
    return torch.stack([x, y, z], -1)
