"""Fixtures of hug's own tests."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from hug_grasp.io.canonical_hand import REQUIRED, array_checksum
from hug_grasp.io.grasps import Grasps
from hug_grasp.model.hug_model import HugConfig
from hug_grasp.model.pointnext import PointNeXtConfig


def write_hand(
    path: Path, version: int = 1, tamper: bool = False, drop: str | None = None, kinematic: bool = False
) -> dict:
    rng = np.random.default_rng(0)
    arrays = {name: rng.normal(size=shape) for name, shape in REQUIRED.items() if name != drop}
    arrays["faces"] = rng.integers(0, 778, size=(1538, 3))
    arrays["tip_vertex_ids"] = np.array([744, 320, 443, 554, 671])
    if "landmark_index" in arrays:  # the reader checks the indices, not only the shapes
        arrays["landmark_index"] = np.array(
            [0, 13, 14, 15, 16, 1, 2, 3, 17, 4, 5, 6, 18, 10, 11, 12, 19, 7, 8, 9, 20]
        )
    if kinematic:  # a valid MANO tree and skinning weights; random geometry
        arrays["parents"] = np.array([-1, 0, 1, 2, 0, 4, 5, 0, 7, 8, 0, 10, 11, 0, 13, 14])
        w = rng.random((778, 16))
        arrays["lbs_weights"] = w / w.sum(1, keepdims=True)
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        arrays["palm_axes"] = q * np.sign(np.linalg.det(q))  # a rotation: the palm frame's axes
    header = {
        "format": "hug.canonical_hand",
        "version": version,
        "side": "right",
        "source": "surrogate",
        "model_file": "X.pkl",
        "checksum": array_checksum(arrays),
    }
    if tamper:
        arrays["rest_joints"] = arrays["rest_joints"] + 1.0
    np.savez(path, header=np.array(json.dumps(header)), **arrays)
    return arrays


@pytest.fixture(name="write_hand")
def write_hand_fixture():
    """A writer of random canonical-hand files built from the format spec (docs/formats.md)."""
    return write_hand


def tiny_config() -> HugConfig:
    """A model small enough for unit tests (seconds on a CPU)."""
    pointnext = PointNeXtConfig(width=8, blocks=(1, 1, 1), strides=(1, 4, 4), decode_to=1)
    sizes = {
        "fusion_dim": 32,
        "fusion_layers": 1,
        "fusion_heads": 2,
        "flow_dim": 32,
        "flow_blocks": 1,
        "flow_heads": 2,
    }
    return HugConfig(
        image_encoder="small",
        small_image_dim=16,
        pointnext=pointnext,
        token_level=1,
        fourier_size=16,
        **sizes,
    )


@pytest.fixture(name="tiny_config")
def tiny_config_fixture():
    return tiny_config


def bench_grasps(views: list[str], objects: list[str]) -> Grasps:
    """World-frame grasps (identity poses) that name a view and an object each, as 'hug bench'
    writes them: what the scoring code reads besides the outcomes."""
    n = len(views)
    return Grasps(
        wrist_position=np.zeros((n, 3)),
        wrist_rotation=np.tile(np.eye(3), (n, 1, 1)),
        finger_rotations=np.tile(np.eye(3), (n, 15, 1, 1)),
        landmarks=np.zeros((n, 21, 3)),
        frame="world",
        object_id=np.array(objects),
        view_id=np.array(views),
    )


@pytest.fixture(name="bench_grasps")
def bench_grasps_fixture():
    return bench_grasps
