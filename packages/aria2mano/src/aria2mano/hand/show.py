"""Posing a model for ``aria2mano hand show``: named poses or a pose file -> PNG."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from aria2mano.errors import InputError
from aria2mano.hand.anatomy import anatomy_frames
from aria2mano.hand.layer import ManoLayer, as_rotation_matrices
from aria2mano.hand.model_file import load_mano
from aria2mano.hand.poses import named_pose
from aria2mano.hand.render import draw_hands


def load_pose_file(path: Path) -> torch.Tensor:
    """(15, 3) axis-angles or (15, 3, 3) matrices from an .npy file -> (15, 3, 3)."""
    try:
        arr = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise InputError(f"{path}: cannot read pose file ({exc})") from None
    if arr.shape not in ((15, 3), (45,), (15, 3, 3)):
        raise InputError(f"{path}: pose shape {arr.shape}, expected (15, 3), (45,) or (15, 3, 3)")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{path}: pose contains NaN or infinite values")
    return as_rotation_matrices(torch.as_tensor(arr, dtype=torch.float64)[None], 15, str(path))[0]


def render_poses(
    load_side: str,
    mano_dir: Path | None,
    betas: np.ndarray | None,
    names: list[str],
    pose_file: Path | None,
    *,
    output: Path,
) -> None:
    model = load_mano(load_side, mano_dir)  # type: ignore[arg-type]
    layer = ManoLayer(model, dtype=torch.float64)
    frames = torch.as_tensor(anatomy_frames(model.rest_joints(), model.side))
    b = torch.as_tensor(np.zeros(10) if betas is None else betas, dtype=torch.float64)
    poses = [(n, named_pose(n, layer, frames, b)) for n in names]
    if pose_file is not None:
        poses.append((pose_file.stem, load_pose_file(pose_file)))
    panels = []
    with torch.no_grad():
        for title, rot in poses:
            out = layer(b[None], None, rot[None])
            panels.append((title, out.vertices[0].numpy(), model.faces, out.landmarks[0].numpy()))
    draw_hands(panels, output)
