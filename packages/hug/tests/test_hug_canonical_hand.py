"""The canonical-hand reader, on files written here from the format spec (docs/formats.md)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from hug_grasp.cli import main
from hug_grasp.errors import InputError
from hug_grasp.io.canonical_hand import array_checksum, load_canonical_hand


def test_reads_valid_file(tmp_path: Path, write_hand) -> None:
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
def test_rejects_bad_files(tmp_path: Path, kwargs: dict, match: str, write_hand) -> None:
    write_hand(tmp_path / "hand.npz", **kwargs)
    with pytest.raises(InputError, match=match):
        load_canonical_hand(tmp_path / "hand.npz")


def test_cli_reports_one_line_exit_2(tmp_path: Path, write_hand) -> None:
    write_hand(tmp_path / "hand.npz", version=7)
    args = ["hand-info"] if "hug" == "hug" else ["hand", "info"]
    result = CliRunner().invoke(main, [*args, str(tmp_path / "hand.npz")])
    assert result.exit_code == 2
    assert result.output.startswith("error: ")
    assert result.output.count("\n") == 1
    result = CliRunner().invoke(main, ["--version"])
    assert result.exit_code == 0
    assert "0.1.0" in result.output


@pytest.mark.parametrize(
    ("change", "match"),
    [
        (lambda a, h: a["rest_vertices"].__setitem__((5, 0), np.nan), "rest_vertices: 1 values are NaN"),
        (lambda a, h: a.__setitem__("faces", a["faces"] + 1000), "faces: expected integer indices in 0..777"),
        (
            lambda a, h: a.__setitem__("landmark_index", a["landmark_index"] * 1.0),
            "landmark_index: expected integer",
        ),
        (lambda a, h: h.__setitem__("side", "both"), "side: expected 'right' or 'left'"),
    ],
)
def test_what_the_checksum_cannot_tell_is_checked(tmp_path: Path, write_hand, change, match: str) -> None:
    """A writer given NaN or bad indices checksums them faithfully: the reader refuses them."""
    import json

    write_hand(tmp_path / "h.npz")
    with np.load(tmp_path / "h.npz") as z:
        arrays = {k: z[k] for k in z.files if k != "header"}
        header = json.loads(str(z["header"]))
    change(arrays, header)
    header["checksum"] = array_checksum(arrays)
    np.savez(tmp_path / "h.npz", header=np.array(json.dumps(header)), **arrays)
    with pytest.raises(InputError, match=match):
        load_canonical_hand(tmp_path / "h.npz")
