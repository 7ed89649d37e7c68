"""aria2mano writes the canonical hand; hug and aria2mesh read it -- through the CLIs only."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

CLIS = ("aria2mano", "aria2mesh", "hug")


def run(cli: str, *args: str) -> subprocess.CompletedProcess[str]:
    """Run an installed CLI, preferring the one next to this interpreter (the test venv's)."""
    local = Path(sys.executable).parent / cli
    exe = str(local) if local.exists() else cli
    return subprocess.run([exe, *args], capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("cli", CLIS)
def test_versions(cli: str) -> None:
    out = run(cli, "--version")
    assert out.returncode == 0, out.stderr
    assert re.search(rf"{cli}, version \d+\.\d+\.\d+", out.stdout)


@pytest.mark.parametrize("cli", CLIS)
def test_help_lists_commands(cli: str) -> None:
    out = run(cli, "--help")
    assert out.returncode == 0
    assert "Commands:" in out.stdout


@pytest.mark.parametrize("side", ["right", "left"])
def test_export_then_read_elsewhere(tmp_path: Path, side: str) -> None:
    hand = tmp_path / "hand.npz"
    beta = ",".join(["0.5"] + ["0"] * 9)
    out = run("aria2mano", "hand", "export", "--side", side, "--beta", beta, "-o", str(hand))
    assert out.returncode == 0, out.stderr
    checksum = re.search(r"checksum ([0-9a-f]{12})", out.stdout).group(1)
    descriptions = [run("hug", "hand-info", str(hand)), run("aria2mesh", "hand", "info", str(hand))]
    for d in descriptions:
        assert d.returncode == 0, d.stderr
        assert f"{side} hand from surrogate" in d.stdout
        assert checksum in d.stdout
    # Both readers measure the same hand (overall size beta 0.5 -> 1.025 x 18.6 cm).
    lengths = {re.search(r"wrist to middle tip ([\d.]+) cm", d.stdout).group(1) for d in descriptions}
    assert len(lengths) == 1
    assert 18.8 <= float(lengths.pop()) <= 19.4


def test_corrupt_file_fails_cleanly_everywhere(tmp_path: Path) -> None:
    bad = tmp_path / "hand.npz"
    bad.write_bytes(b"\x00" * 100)
    for args in (["hug", "hand-info"], ["aria2mesh", "hand", "info"]):
        out = run(*args, str(bad))
        assert out.returncode == 2
        assert out.stderr.startswith("error: ")
        assert out.stderr.count("\n") == 1
