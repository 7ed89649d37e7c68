"""The aria2mano command line: exports, pictures, and one-line errors with exit code 2."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from aria2mano import __version__
from aria2mano.cli import main


def run(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(main, list(args))
    return result.exit_code, result.output


def test_version_and_help() -> None:
    code, out = run("--version")
    assert code == 0
    assert __version__ in out
    code, out = run("--help")
    assert code == 0
    assert "hand" in out
    code, out = run("hand", "export", "--help")
    assert code == 0
    assert "--mano-dir" in out
    assert "MANO_DIR" in out


def test_export_without_mano(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("MANO_DIR", raising=False)
    code, out = run("hand", "export", "-o", str(tmp_path / "hand.npz"))
    assert code == 0, out
    with np.load(tmp_path / "hand.npz") as npz:
        assert npz["rest_vertices"].shape == (778, 3)
        assert np.all(npz["betas"] == 0)


def test_show_draws_a_hand(tmp_path: Path) -> None:
    png = tmp_path / "hand.png"
    code, out = run("hand", "show", "--pose", "flat", "--pose", "pinch", "-o", str(png))
    assert code == 0, out
    img = np.asarray(Image.open(png).convert("RGB")).astype(float) / 255
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    skin = (r > g) & (g > b) & (r - b > 0.1)  # skin tones: red > green > blue
    assert img.shape[1] > 2 * img.shape[0] * 0.8  # two panels side by side
    assert 0.03 < skin.mean() < 0.5


@pytest.mark.parametrize(
    "args,match",
    [
        (["hand", "export", "--mano-dir", "/no/such/dir"], "--mano-dir /no/such/dir: not a folder"),
        (["hand", "export", "--beta", "1,2,3"], "--beta: expected 10 values, got 3"),
        (["hand", "export", "--beta", "nan,0,0,0,0,0,0,0,0,0"], "--beta: contains NaN"),
        (["hand", "export", "--beta", "a,b"], "--beta: expected 10 comma-separated numbers"),
        (["hand", "show", "--pose-file", "POSE_NAN"], "pose contains NaN"),
        (["hand", "show", "--pose-file", "POSE_SHAPE"], "pose shape (4, 3)"),
    ],
)
def test_bad_input_is_one_line_exit_2(tmp_path: Path, args: list[str], match: str) -> None:
    np.save(tmp_path / "nan.npy", np.full((15, 3), np.nan))
    np.save(tmp_path / "shape.npy", np.zeros((4, 3)))
    subst = {"POSE_NAN": str(tmp_path / "nan.npy"), "POSE_SHAPE": str(tmp_path / "shape.npy")}
    args = [subst.get(a, a) for a in args] + ["-o", str(tmp_path / "out.npz")]
    code, out = run(*args)
    assert code == 2
    assert out.startswith("error: ")
    assert match in out
    assert out.count("\n") == 1
    assert "Traceback" not in out
    assert not (tmp_path / "out.npz").exists()


def test_empty_mano_dir_env_is_surrogate(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("MANO_DIR", str(tmp_path / "absent"))
    code, out = run("hand", "export", "-o", str(tmp_path / "hand.npz"))
    assert code == 2
    assert "$MANO_DIR" in out
