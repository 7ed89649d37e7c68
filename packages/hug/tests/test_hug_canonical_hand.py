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
    assert result.output.startswith("error: ") and result.output.count("\n") == 1
    result = CliRunner().invoke(main, ["--version"])
    assert result.exit_code == 0 and "0.1.0" in result.output
