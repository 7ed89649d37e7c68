"""The robot hand config reader checks every field it uses and names it (docs/formats.md §11)."""

from __future__ import annotations

import json
import shutil
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from hug_grasp.errors import InputError
from hug_grasp.robots.config import load_robot_hand, read_robot_hand


def _edited(tmp_path: Path, edit) -> Path:
    shipped = Path(str(resources.files("hug_grasp.robots")))
    shutil.copy(shipped / "ability_right.urdf", tmp_path / "ability_right.urdf")
    doc = json.loads((shipped / "ability_right.json").read_text())
    doc = edit(doc) or doc
    (tmp_path / "hand.json").write_text(json.dumps(doc))
    return tmp_path / "hand.json"


def _set(path: list, value):
    def edit(doc):
        node = doc
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value

    return edit


def test_an_unchanged_copy_reads_as_the_shipped_hand(tmp_path: Path) -> None:
    copy, shipped = read_robot_hand(_edited(tmp_path, lambda d: None)), load_robot_hand("ability")
    assert copy.joints == shipped.joints
    assert np.array_equal(copy.upper, shipped.upper)
    assert copy.correspondences == shipped.correspondences
    assert np.array_equal(copy.T_palm_robot, shipped.T_palm_robot)


MIRROR = np.diag([-1.0, 1, 1, 1]).tolist()
CASES = {
    "a top-level list": (lambda d: [d], "expected a JSON object"),
    "a joint without upper": (
        lambda d: d["joints"][0].pop("upper") and None,
        "joints[0].upper: expected a finite number",
    ),
    "limits swapped": (
        lambda d: d["joints"][1].update(lower=d["joints"][1]["upper"], upper=d["joints"][1]["lower"]),
        "joints[1]: lower",
    ),
    "an upper limit as a string": (_set(["joints", 2, "upper"], "1.5"), "joints[2].upper"),
    "a joint listed twice": (lambda d: d["joints"].append(dict(d["joints"][0])), "listed twice"),
    "open outside the limits": (_set(["joints", 0, "open"], 5.0), "joints[0].open"),
    "a mirrored T_palm_robot": (_set(["T_palm_robot"], MIRROR), "det +1"),
    "T_palm_robot in millimetres": (
        lambda d: d.update(T_palm_robot=(np.eye(4) * [1000, 1000, 1000, 1]).tolist()),
        "not orthonormal",
    ),
    "a NaN in T_palm_robot": (_set(["T_palm_robot", 0, 3], float("nan")), "finite 4x4"),
    "a landmark out of range": (_set(["correspondences", 0, "landmark"], 21), "correspondences[0].landmark"),
    "a urdf outside the folder": (_set(["description", "urdf"], "../x.urdf"), "description.urdf"),
    "tip links as a list": (_set(["tip_links"], ["thumb_L2"]), "tip_links"),
}


@pytest.mark.parametrize("case", CASES)
def test_a_bad_field_is_named(case: str, tmp_path: Path) -> None:
    edit, says = CASES[case]
    with pytest.raises(InputError, match=None) as error:
        read_robot_hand(_edited(tmp_path, edit))
    assert says in str(error.value)
    assert str(tmp_path / "hand.json") in str(error.value)
