"""Grasps files: round trip and one-line errors for malformed content."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from aria2mesh.errors import InputError
from aria2mesh.io.grasps import Grasps, read_grasps, write_grasps


def make(n: int = 3) -> Grasps:
    rng = np.random.default_rng(0)
    return Grasps(
        rng.normal(size=(n, 3)),
        Rotation.random(n, random_state=1).as_matrix(),
        Rotation.random(n * 15, random_state=2).as_matrix().reshape(n, 15, 3, 3),
        rng.normal(size=(n, 21, 3)),
        object_id=np.array(["a", "b", "c"][:n]),
        score=np.ones(n),
        seed=4,
    )


def test_round_trip(tmp_path: Path) -> None:
    g = make()
    back = read_grasps(write_grasps(g, tmp_path / "g.grasps.npz"))
    np.testing.assert_allclose(back.wrist_position, g.wrist_position, atol=1e-6)
    np.testing.assert_allclose(back.finger_rotations, g.finger_rotations, atol=1e-6)
    assert list(back.object_id) == ["a", "b", "c"]
    assert back.seed == 4
    assert back.frame == "world"


def _corrupt(tmp_path: Path, **changes: object) -> Path:
    path = write_grasps(make(), tmp_path / "g.grasps.npz")
    arrays = dict(np.load(path))
    header = json.loads(str(arrays["header"]))
    for k, v in changes.items():
        if k == "header":
            header.update(v)  # type: ignore[arg-type]
        elif v is None:
            arrays.pop(k)
        else:
            arrays[k] = v
    arrays["header"] = np.array(json.dumps(header))
    np.savez(path, **arrays)
    return path


@pytest.mark.parametrize(
    "changes,match",
    [
        ({"wrist_position": np.zeros((3, 2))}, "wrist_position has shape"),
        ({"finger_rotations": np.zeros((3, 14, 3, 3))}, "finger_rotations has shape"),
        ({"landmarks": np.full((3, 21, 3), np.nan)}, "landmarks contains NaN"),
        ({"wrist_rotation": np.tile(np.eye(3) * 2, (3, 1, 1))}, "not rotation matrices"),
        ({"header": {"frame": None}}, "header.frame"),
        ({"header": {"frame": "camera", "T_world_camera": None}}, "need header.T_world_camera"),
        ({"header": {"version": 3}}, "hug.grasps version 3, this reader knows 1"),
        ({"object_id": np.array(["a"])}, "object_id has 1 entries"),
        ({"landmarks": None}, "missing array 'landmarks'"),
    ],
)
def test_bad_files(tmp_path: Path, changes: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        read_grasps(_corrupt(tmp_path, **changes))
