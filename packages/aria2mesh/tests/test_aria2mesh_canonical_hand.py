"""The canonical-hand reader, on files written here from the format spec (docs/formats.md)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from aria2mesh.cli import main
from aria2mesh.errors import InputError
from aria2mesh.io.canonical_hand import REQUIRED, array_checksum, load_canonical_hand


def write_hand(path: Path, version: int = 1, tamper: bool = False, drop: str | None = None) -> dict:
    rng = np.random.default_rng(0)
    arrays = {name: rng.normal(size=shape) for name, shape in REQUIRED.items() if name != drop}
    arrays["faces"] = rng.integers(0, 778, size=(1538, 3))
    arrays["tip_vertex_ids"] = np.array([744, 320, 443, 554, 671])
    if "landmark_index" in arrays:  # the reader checks the indices, not only the shapes
        arrays["landmark_index"] = np.array(
            [0, 13, 14, 15, 16, 1, 2, 3, 17, 4, 5, 6, 18, 10, 11, 12, 19, 7, 8, 9, 20]
        )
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


def test_reads_valid_file(tmp_path: Path) -> None:
    arrays = write_hand(tmp_path / "hand.npz")
    hand = load_canonical_hand(tmp_path / "hand.npz")
    assert hand.side == "right"
    np.testing.assert_array_equal(hand["rest_vertices"], arrays["rest_vertices"])


def test_checksum_is_order_independent() -> None:
    a = {"x": np.arange(3), "y": np.ones((2, 2))}
    assert array_checksum(a) == array_checksum({"y": a["y"], "x": a["x"]})
    assert array_checksum(a) != array_checksum({"x": np.arange(3), "y": np.ones((4,))})


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"version": 2}, "version 2"),
        ({"tamper": True}, "checksum mismatch"),
        ({"drop": "lbs_weights"}, "missing array 'lbs_weights'"),
    ],
)
def test_rejects_bad_files(tmp_path: Path, kwargs: dict, match: str) -> None:
    write_hand(tmp_path / "hand.npz", **kwargs)
    with pytest.raises(InputError, match=match):
        load_canonical_hand(tmp_path / "hand.npz")


def test_cli_reports_one_line_exit_2(tmp_path: Path) -> None:
    write_hand(tmp_path / "hand.npz", version=7)
    args = ["hand-info"] if "aria2mesh" == "hug" else ["hand", "info"]
    result = CliRunner().invoke(main, [*args, str(tmp_path / "hand.npz")])
    assert result.exit_code == 2
    assert result.output.startswith("error: ")
    assert result.output.count("\n") == 1
    result = CliRunner().invoke(main, ["--version"])
    assert result.exit_code == 0
    assert "0.1.0" in result.output
