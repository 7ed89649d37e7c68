"""Fixtures of hug's own tests."""

from __future__ import annotations

import io
import json
import tarfile
from pathlib import Path

import cv2
import numpy as np
import pytest
import torch

from hug_grasp.io.canonical_hand import REQUIRED, array_checksum
from hug_grasp.io.grasps import Grasps
from hug_grasp.model.hug_model import HugConfig, HugModel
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


DATASET_K = [[200.0, 0.0, 111.5], [0.0, 200.0, 111.5], [0.0, 0.0, 1.0]]


def dataset_entry(key: str, wrist_x: float) -> dict[str, bytes]:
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
    record = {"key": key, "K": DATASET_K, "click": [112, 112], "grasp": grasp}
    png = lambda a: cv2.imencode(".png", a)[1].tobytes()
    return {
        "json": json.dumps(record).encode(),
        "rgb.jpg": cv2.imencode(".jpg", rgb)[1].tobytes(),
        "depth.png": png(depth),
        "mask.png": png(mask),
    }


def write_dataset(root: Path, wrists: list[float]) -> Path:
    """A one-shard ``hug.dataset`` folder of ``dataset_entry``s, one per wrist x (keys rec/000000...)."""
    root.mkdir(parents=True)
    (root / "shards").mkdir()
    with tarfile.open(root / "shards" / "000000.tar", "w") as tar:
        for i, x in enumerate(wrists):
            for member, data in dataset_entry(f"rec/{i:06d}", x).items():
                info = tarfile.TarInfo(f"rec_{i:06d}.{member}")
                info.size = len(data)
                tar.addfile(info, io.BytesIO(data))
    doc = {"format": "hug.dataset", "version": 1, "hand": "hand.npz", "index": "index.csv"}
    doc |= {"subsets": [], "shards": [{"path": "shards/000000.tar"}]}
    (root / "dataset.json").write_text(json.dumps(doc))
    return root


@pytest.fixture(name="write_dataset")
def write_dataset_fixture():
    """A writer of small ``hug.dataset`` folders (``write_dataset``)."""
    return write_dataset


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


# --- random models and scenes for the engine tests (test_numpy_engine, test_guidance) ---


def random_model(cfg) -> HugModel:
    """A model whose every weight and BatchNorm statistic is random (AdaLN-Zero starts at zero:
    an untrained flow would output 0 whatever the engine)."""
    torch.manual_seed(0)
    model = HugModel(cfg).eval()
    with torch.no_grad():
        for name, p in model.named_parameters():
            p.add_(torch.randn_like(p) * (0.3 if "weight" in name else 0.1))
        for name, b in model.named_buffers():
            if name.endswith("running_mean"):
                b.normal_(0, 0.2)
            elif name.endswith("running_var"):
                b.uniform_(0.5, 2.0)
    return model


def torch_run(model: HugModel, inputs: dict, noise: np.ndarray, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """The torch model's scene tokens and sampled states from ``noise`` (the loop of HugModel.sample)."""
    batch = {k: torch.from_numpy(v)[None] for k, v in inputs.items()}
    with torch.no_grad():
        scene = model.encode_scene(batch)
        prepared = model.flow.prepare(scene)
        x = torch.from_numpy(noise)
        for k in range(steps):
            x = x - model.flow(x, torch.full((1,), 1.0 - k / steps), prepared=prepared) / steps
    return scene[0].numpy(), x.numpy()


def scene_inputs(num_points: int) -> dict[str, np.ndarray]:
    """A view's inputs: a textured image, a bumpy surface 0.5 m away around the query."""
    rng = np.random.default_rng(3)
    xy = rng.uniform(-0.15, 0.15, (num_points, 2)).astype(np.float32)
    z = 0.5 + 0.05 * np.sin(20 * xy[:, :1]) * np.cos(15 * xy[:, 1:])
    return {
        "image": rng.integers(0, 256, (3, 224, 224), dtype=np.uint8),
        "points": np.concatenate([xy, z], 1).astype(np.float32),
        "colours": rng.uniform(0, 1, (num_points, 3)).astype(np.float32),
        "query": np.array([0.01, -0.02, 0.5], np.float32),
        "query_pixel": np.array([116.0, 103.0], np.float32),
        "K": np.array([[220.0, 0, 112], [0, 220.0, 112], [0, 0, 1]], np.float32),
    }


@pytest.fixture(name="random_model")
def random_model_fixture():
    return random_model


@pytest.fixture(name="torch_run")
def torch_run_fixture():
    return torch_run


@pytest.fixture(name="scene_inputs")
def scene_inputs_fixture():
    return scene_inputs
