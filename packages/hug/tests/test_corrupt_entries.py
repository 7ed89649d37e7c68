"""A dataset entry whose grasp is not finite is never trained on and never skipped in silence:
the stream stops on it, naming the shard and the entry (an entry that is merely unusable, too
few points near the query, is skipped as before)."""

from __future__ import annotations

import io
import json
import tarfile
from pathlib import Path

import cv2
import numpy as np
import pytest

from hug_grasp.data.samples import SampleParams
from hug_grasp.data.stream import GraspStream, StreamParams
from hug_grasp.errors import CorruptEntry

K = [[200.0, 0.0, 111.5], [0.0, 200.0, 111.5], [0.0, 0.0, 1.0]]


def entry(key: str, wrist_x: float) -> dict[str, bytes]:
    """One 224 x 224 entry: a table at 0.8 m, a 6 cm box at 0.6 m under the click, its mask."""
    depth = np.full((224, 224), 800, np.uint16)
    depth[90:134, 90:134] = 600
    mask = np.zeros((224, 224), np.uint8)
    mask[90:134, 90:134] = 255
    rgb = np.random.default_rng(0).integers(0, 255, (224, 224, 3), dtype=np.uint8)
    grasp = {
        "wrist_position": [wrist_x, 0.0, 0.5],
        "wrist_rotation": np.eye(3).tolist(),
        "finger_rotations": np.tile(np.eye(3), (15, 1, 1)).tolist(),
    }
    record = {"key": key, "K": K, "click": [112, 112], "grasp": grasp}
    png = lambda a: cv2.imencode(".png", a)[1].tobytes()
    return {
        "json": json.dumps(record).encode(),
        "rgb.jpg": cv2.imencode(".jpg", rgb)[1].tobytes(),
        "depth.png": png(depth),
        "mask.png": png(mask),
    }


def write_dataset(root: Path, wrists: list[float]) -> Path:
    root.mkdir(parents=True)
    (root / "shards").mkdir()
    with tarfile.open(root / "shards" / "000000.tar", "w") as tar:
        for i, x in enumerate(wrists):
            for member, data in entry(f"rec/{i:06d}", x).items():
                info = tarfile.TarInfo(f"rec_{i:06d}.{member}")
                info.size = len(data)
                tar.addfile(info, io.BytesIO(data))
    doc = {"format": "hug.dataset", "version": 1, "hand": "hand.npz", "index": "index.csv"}
    doc |= {"subsets": [], "shards": [{"path": "shards/000000.tar"}]}
    (root / "dataset.json").write_text(json.dumps(doc))
    return root


def test_a_nan_grasp_stops_the_stream_naming_shard_and_entry(tmp_path: Path) -> None:
    params = StreamParams(SampleParams(n_points=256), shuffle_buffer=0)
    good = list(GraspStream(write_dataset(tmp_path / "good", [0.0, 0.01]), params))
    assert [s["key"] for s in good] == ["rec/000000", "rec/000001"]
    assert all(np.isfinite(s["target"]).all() for s in good)
    bad = write_dataset(tmp_path / "bad", [0.0, float("nan"), 0.01])
    with pytest.raises(
        CorruptEntry, match=r"bad/shards/000000\.tar: rec/000001: non-finite values in the entry's target"
    ):
        list(GraspStream(bad, params))
