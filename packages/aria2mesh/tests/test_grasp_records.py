"""hug.grasp_records as bench score reads them: a good file reads; a grasp listed twice, a NaN, an
empty list, a foreign object are each one error naming the record and field."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from aria2mesh.errors import InputError
from aria2mesh.io.grasp_records import read_grasp_records


def record(k: int, **changes) -> dict:
    r = {"grasp": k, "object": "mug", "success": True, "stage": "success", "intersecting": False}
    r |= {
        "contact_error_m": 0.01,
        "penetration_depth_m": 0.0,
        "miss_distance_m": None,
        "penetration_volume_pct": 0,
    }
    return r | changes


def write(path: Path, grasps) -> Path:
    path.write_text(
        json.dumps({"format": "hug.grasp_records", "version": 1, "robot": "ability", "grasps": grasps})
    )
    return path


def test_a_good_file_reads(tmp_path: Path) -> None:
    header, records = read_grasp_records(write(tmp_path / "r.json", [record(0), record(1)]), {"mug"})
    assert header["robot"] == "ability"
    assert [r["grasp"] for r in records] == [0, 1]


@pytest.mark.parametrize(
    ("grasps", "says"),
    [
        ([record(0), record(1), record(0)], r"grasps\[2\]\.grasp: 0 is also grasps\[0\] \(listed twice\?\)"),
        (
            [record(0, contact_error_m=float("nan"))],
            r"grasps\[0\]\.contact_error_m: expected a finite number",
        ),
        ([record(0, miss_distance_m="1")], r"grasps\[0\]\.miss_distance_m: expected a finite number"),
        ([], "grasps: expected a non-empty list"),
        ([record(0, object="bowl")], r"grasps\[0\]\.object: 'bowl' is not an object"),
    ],
)
def test_a_bad_record_is_named(tmp_path: Path, grasps, says: str) -> None:
    with pytest.raises(InputError, match=says):
        read_grasp_records(write(tmp_path / "r.json", grasps), {"mug"})
