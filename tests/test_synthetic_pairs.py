"""``aria2mesh bench pairs``: synthetic training pairs (rendered views x oracle grasps) as a
``hug.dataset`` that hug reads and trains on (docs/formats.md §6, source "synthetic").

Slow: uses the --tiny synthetic world's bench (made once per test session) and renders a few
views of its scenes.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh
from scipy.spatial import cKDTree

from aria2mesh.bench.pairs import model_window
from aria2mesh.io.grasps import read_grasps
from hug_grasp.data.dataset import decode_entry, open_dataset, open_datasets
from hug_grasp.data.samples import SampleParams, make_sample
from hug_grasp.data.stream import GraspStream, StreamParams
from hug_grasp.errors import InputError
from hug_grasp.io.rgbd_frame import model_view, read_rgbd_frame

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def pairs(world: Path, tmp_path_factory: pytest.TempPathFactory, cli) -> Path:
    out = tmp_path_factory.mktemp("pairs") / "dataset"
    cli(
        "aria2mesh", "bench", "pairs", "--bench", str(world / "bench"), "-o", str(out), "--views", "3",
        "--subsets", "2,4",
    )  # fmt: skip
    return out


def _entries(root: Path) -> list[dict]:
    import tarfile

    doc = json.loads((root / "dataset.json").read_text())
    out = []
    for shard in doc["shards"]:
        with tarfile.open(root / shard["path"]) as tar:
            members: dict[str, dict[str, bytes]] = {}
            for m in tar.getmembers():
                key, ext = m.name.split(".", 1)
                members.setdefault(key, {})[ext] = tar.extractfile(m).read()
        out += [decode_entry(m) for m in members.values()]
    return out


def test_layout_counts_and_checksums(pairs: Path, world: Path) -> None:
    dataset = open_dataset(pairs)
    doc = dataset.doc
    assert dataset.source == "synthetic"
    bench = json.loads((world / "bench" / "bench.json").read_text())
    digest = hashlib.sha256((world / "bench" / "bench.json").read_bytes()).hexdigest()
    assert doc["synthetic"]["bench_sha256"] == digest
    assert doc["hand_checksum"] == bench["hand_checksum"]
    assert (pairs / "hand.npz").read_bytes() == (world / "bench" / "hand.npz").read_bytes()
    for shard in doc["shards"]:
        assert hashlib.sha256((pairs / shard["path"]).read_bytes()).hexdigest() == shard["sha256"]
    entries = _entries(pairs)
    assert len(entries) == doc["counts"]["entries"] == sum(s["entries"] for s in doc["shards"])
    assert doc["synthetic"]["views_rendered"] == 3 * len({o["scene"] for o in bench["objects"]})
    oracle = read_grasps(world / "bench" / "oracle.grasps.npz")
    seen = {(e["record"]["object_id"], e["record"]["grasp_index"]) for e in entries}
    assert doc["counts"]["grasps"] == len(seen)
    assert len(seen) <= len(oracle)
    assert doc["counts"]["objects"] == len({o for o, _ in seen})
    assert {o for o, _ in seen} <= set(oracle.object_id.tolist())


def test_grasps_round_trip_to_the_oracle(pairs: Path, world: Path) -> None:
    """Each entry's camera-frame grasp, moved back with its T_world_camera, is its oracle grasp."""
    oracle = read_grasps(world / "bench" / "oracle.grasps.npz")
    for e in _entries(pairs):
        r = e["record"]
        i = np.flatnonzero(oracle.object_id == r["object_id"])[r["grasp_index"]]
        T = np.array(r["T_world_camera"])
        assert np.allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-9)
        g, R, t = r["grasp"], T[:3, :3], T[:3, 3]
        np.testing.assert_allclose(R @ g["wrist_position"] + t, oracle.wrist_position[i], atol=1e-9)
        np.testing.assert_allclose(R @ g["wrist_rotation"], oracle.wrist_rotation[i], atol=1e-9)
        np.testing.assert_allclose(np.array(g["landmarks"]) @ R.T + t, oracle.landmarks[i], atol=1e-9)
        np.testing.assert_array_equal(g["finger_rotations"], oracle.finger_rotations[i])


def test_masked_depth_lies_on_the_object(pairs: Path, world: Path) -> None:
    """The window's K and depth are metric: the object's pixels, back-projected and moved into the
    world, lie on the object's mesh (rounding to mm and nearest-neighbour resampling aside)."""
    bench = json.loads((world / "bench" / "bench.json").read_text())
    objects = {o["name"]: o for o in bench["objects"]}
    checked = 0
    for e in _entries(pairs)[::7]:
        r = e["record"]
        o = objects[r["object_id"]]
        mesh = trimesh.load(Path(o["asset"]) / "visual.obj", force="mesh")
        mesh.apply_transform(np.array(o["T_world_object"]))
        K, depth, mask = np.array(r["K"]), e["depth"], e["mask"] & (e["depth"] > 0)
        v, u = np.nonzero(mask)
        z = depth[v, u]
        cam = np.stack([(u - K[0, 2]) / K[0, 0] * z, (v - K[1, 2]) / K[1, 1] * z, z], 1)
        T = np.array(r["T_world_camera"])
        world_points = cam @ T[:3, :3].T + T[:3, 3]
        surface = cKDTree(trimesh.sample.sample_surface_even(mesh, 20000, seed=0)[0])
        distance, _ = surface.query(world_points)
        assert np.median(distance) < 0.002, r["key"]
        assert e["mask"][r["click"][1], r["click"][0]], r["key"]
        checked += 1
    assert checked >= 3


def test_the_window_is_hugs_model_view(world: Path) -> None:
    """aria2mesh's ``model_window`` (written into the pairs) and hug's ``model_view`` (what
    ``hug predict`` and ``hug bench`` cut from a frame) give the same window, K and click: the
    copy is kept identical by this test. Clicks near the image edges exercise the shift."""
    bench = json.loads((world / "bench" / "bench.json").read_text())
    frame = read_rgbd_frame(world / "bench" / bench["views"][0]["file"])
    valid = np.argwhere(frame.depth > 0)
    rng = np.random.default_rng(0)
    clicks = [tuple(int(x) for x in valid[i][::-1]) for i in rng.choice(len(valid), 6, replace=False)]
    clicks += [tuple(int(x) for x in valid[np.argmin(valid[:, 1])][::-1])]  # leftmost valid pixel
    for click in clicks:
        ours = model_window(frame.rgb, frame.depth, frame.depth > 0, frame.K, click)
        theirs = model_view(frame, click)
        np.testing.assert_array_equal(ours[0], theirs.image)
        np.testing.assert_array_equal(ours[1], theirs.depth)
        np.testing.assert_allclose(ours[3], theirs.K, atol=1e-12)
        assert ours[5] == theirs.window
        if theirs.depth[ours[4][1], ours[4][0]] > 0:  # hug moves a click that lost its depth
            assert ours[4] == theirs.click


def test_hug_trains_on_pairs_mixed_with_another_dataset(pairs: Path, tmp_path: Path) -> None:
    """The stream reads the pairs alone and mixed with a second dataset of the same hand; a
    dataset of another hand is refused, naming the file."""
    stream = GraspStream(pairs, StreamParams(shuffle_buffer=0))
    samples = [s for _, s in zip(range(20), stream, strict=False)]
    assert len(samples) == 20
    for s in samples:
        assert np.isfinite(s["target"]).all()
        assert s["points"].shape == (4096, 3)
    entry = _entries(pairs)[0]
    sample = make_sample(entry, SampleParams(random_query=False), np.random.default_rng(0))
    u, v = entry["record"]["click"]
    np.testing.assert_allclose(sample["query"][2], entry["depth"][v, u], atol=1e-6)
    twin = tmp_path / "twin"  # hard links: a dataset's files stay in its folder (symlinks out are refused)
    shutil.copytree(pairs, twin, copy_function=os.link)
    mixed = GraspStream(open_datasets([pairs, twin]), StreamParams(shuffle_buffer=0))
    assert len(mixed.shards) == 2 * len(stream.shards)
    other = tmp_path / "other"
    shutil.copytree(pairs, other, copy_function=os.link, ignore=shutil.ignore_patterns("dataset.json"))
    doc = json.loads((pairs / "dataset.json").read_text())
    (other / "dataset.json").write_text(json.dumps({**doc, "hand_checksum": "0" * 16}))
    with pytest.raises(InputError, match=r"other/dataset.json: hand_checksum .* differs"):
        open_datasets([pairs, other])


def test_subsets_nest_by_object(pairs: Path) -> None:
    """Subset '<n>obj' holds every entry of the first n objects in rank order, and nothing else."""
    import csv

    dataset = open_dataset(pairs)
    with open(pairs / "index.csv", newline="") as f:
        rows = sorted(csv.DictReader(f), key=lambda r: int(r["rank"]))
    records = {e["record"]["key"]: e["record"] for e in _entries(pairs)}
    order = list(dict.fromkeys(r["recording"] for r in rows))
    assert [s["name"] for s in dataset.doc["subsets"]] == ["2obj", "4obj", "all"]
    subsets = {s["name"]: s for s in dataset.doc["subsets"]}
    for n in (2, 4):
        mine = [r for r in rows if r["recording"] in order[:n]]
        assert dataset.subset_keys(f"{n}obj") == {r["key"] for r in mine}
        # distinct grasps: (object, oracle grasp) pairs, read from each entry's own record
        grasps = {(r["recording"], records[r["key"]]["grasp_index"]) for r in mine}
        assert subsets[f"{n}obj"]["objects"] == n
        assert subsets[f"{n}obj"]["grasps"] == len(grasps)
    assert subsets["all"]["grasps"] == dataset.doc["counts"]["grasps"]
    assert dataset.subset_keys("2obj") < dataset.subset_keys("4obj") < dataset.subset_keys("all")


def test_bad_outputs_are_refused(pairs: Path, world: Path, cli, tmp_path: Path) -> None:
    many = cli(
        "aria2mesh", "bench", "pairs", "--bench", str(world / "bench"), "-o", str(tmp_path / "many"),
        "--subsets", "99", check=False,
    )  # fmt: skip
    assert many.returncode == 2
    assert "99 objects asked for" in many.stderr
    assert len(many.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "many" / "shards").exists()
    inside = cli(
        "aria2mesh", "bench", "pairs", "--bench", str(world / "bench"), "-o", str(world / "bench" / "p"),
        check=False,
    )  # fmt: skip
    assert inside.returncode == 2
    assert len(inside.stderr.strip().splitlines()) == 1
    # the CLI's check for every command answers first, naming both flags
    assert "is inside the input --bench" in inside.stderr
    assert not (world / "bench" / "p").exists()
    again = cli("aria2mesh", "bench", "pairs", "--bench", str(world / "bench"), "-o", str(pairs), check=False)
    assert again.returncode == 2
    assert "already holds a dataset" in again.stderr
    assert len(again.stderr.strip().splitlines()) == 1


def test_help_names_the_format() -> None:
    from click.testing import CliRunner

    from aria2mesh.cli import main

    out = CliRunner().invoke(main, ["bench", "pairs", "--help"])
    assert out.exit_code == 0
    assert "hug.dataset" in out.output
    assert sys.executable
