"""hug's dataset reader on a dataset exported by aria2mano from the synthetic world (only the
files cross the package boundary). Slow: shares the session's processed world."""

from __future__ import annotations

import csv
import json
import tarfile
from pathlib import Path

import numpy as np
import pytest
import torch
from torch.utils.data import DataLoader

from hug_grasp.data.grasp_state import rotation_6d_to_matrix_np
from hug_grasp.data.samples import SampleParams
from hug_grasp.data.stream import GraspStream, StreamParams, collate
from hug_grasp.errors import InputError

pytestmark = pytest.mark.slow


def records(dataset: Path) -> dict[str, dict]:
    out = {}
    for shard in sorted((dataset / "shards").glob("*.tar")):
        with tarfile.open(shard) as tar:
            for m in tar.getmembers():
                if m.name.endswith(".json"):
                    r = json.loads(tar.extractfile(m).read())
                    out[r["key"]] = r
    return out


def test_samples_decode_back_to_the_grasp(processed) -> None:
    _, dataset = processed
    truth = records(dataset)
    params = StreamParams(sample=SampleParams(random_query=False), shuffle_buffer=0)
    samples = list(GraspStream(dataset, params))
    assert {s["key"] for s in samples} == set(truth)
    for s in samples:
        r = truth[s["key"]]
        assert s["image"].shape == (3, 224, 224)
        assert s["points"].shape == (4096, 3)
        assert s["image"].dtype == np.uint8
        assert s["points"].dtype == s["colours"].dtype == np.float32
        assert float(np.linalg.norm(s["points"] - s["query"], axis=1).max()) <= 0.3 + 1e-6
        t = s["target"].astype(np.float64)
        assert np.allclose(t[:3] + s["query"], r["grasp"]["wrist_position"], atol=1e-5)
        assert np.allclose(rotation_6d_to_matrix_np(t[3:9]), r["grasp"]["wrist_rotation"], atol=1e-5)
        fingers = rotation_6d_to_matrix_np(t[9:].reshape(15, 6))
        assert np.allclose(fingers, r["grasp"]["finger_rotations"], atol=1e-5)
        # The query is the clicked pixel's depth, on the object.
        u, v = np.round(s["query_pixel"]).astype(int).tolist()
        K = np.array(r["K"])
        uv = K @ s["query"].astype(np.float64)
        assert np.allclose(uv[:2] / uv[2], [u, v], atol=0.5)


def test_ranks_and_workers_split_the_shards(processed) -> None:
    _, dataset = processed
    everything = set(records(dataset))
    seen = []
    for rank in range(2):
        stream = GraspStream(dataset, StreamParams(shuffle_buffer=16), rank=rank, world_size=2)
        loader = DataLoader(stream, batch_size=4, num_workers=2, collate_fn=collate)
        seen.append([k for batch in loader for k in batch["key"]])
    assert len(seen[0]) + len(seen[1]) == len(everything)  # every entry exactly once per epoch
    assert set(seen[0]) | set(seen[1]) == everything
    assert not set(seen[0]) & set(seen[1])


def test_subsets_and_bad_input(processed, tmp_path: Path) -> None:
    _, dataset = processed
    doc = json.loads((dataset / "dataset.json").read_text())
    small = next(s for s in doc["subsets"] if s["name"] == "20")
    keys = {s["key"] for s in GraspStream(dataset, StreamParams(subset="20", shuffle_buffer=0))}
    with open(dataset / "index.csv", newline="") as f:
        ranked = {r["key"] for r in csv.DictReader(f) if int(r["rank"]) < small["size"]}
    assert keys == ranked
    assert len(keys) == small["size"]
    with pytest.raises(InputError, match=r"dataset\.json: subset 'huge' is not one of"):
        GraspStream(dataset, StreamParams(subset="huge"))
    with pytest.raises(InputError, match=r"dataset\.json: expected an aria2mano dataset"):
        GraspStream(tmp_path)


def test_hand_kinematics_reproduce_the_exported_landmarks(processed) -> None:
    """hug poses the dataset's hand.npz itself; its landmarks equal those aria2mano stored."""
    from hug_grasp.hand.kinematics import HandKinematics
    from hug_grasp.io.canonical_hand import load_canonical_hand

    _, dataset = processed
    kin = HandKinematics(load_canonical_hand(dataset / "hand.npz"), dtype=torch.float64)
    grasps = [r["grasp"] for r in records(dataset).values()]
    out = kin(
        torch.tensor([g["wrist_position"] for g in grasps], dtype=torch.float64),
        torch.tensor([g["wrist_rotation"] for g in grasps], dtype=torch.float64),
        torch.tensor([g["finger_rotations"] for g in grasps], dtype=torch.float64),
    )
    stored = torch.tensor([g["landmarks"] for g in grasps], dtype=torch.float64)
    assert float((out - stored).norm(dim=-1).max()) < 1e-5  # the entries store float32-rounded values
