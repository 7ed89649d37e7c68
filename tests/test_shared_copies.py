"""Modules kept on purpose as copies in each package (the packages share files, never code) must
stay identical, apart from the package's own name."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SOURCES = {
    "aria2mano": ROOT / "packages/aria2mano/src/aria2mano",
    "aria2mesh": ROOT / "packages/aria2mesh/src/aria2mesh",
    "hug_grasp": ROOT / "packages/hug/src/hug_grasp",
}
COPIES = ["io/atomic.py"]


def normalised(package: str, relative: str) -> str:
    return (SOURCES[package] / relative).read_text().replace(package, "<package>")


@pytest.mark.parametrize("relative", COPIES)
def test_copies_are_identical(relative: str) -> None:
    texts = {package: normalised(package, relative) for package in SOURCES}
    reference = texts["aria2mano"]
    differing = [package for package, text in texts.items() if text != reference]
    assert not differing, f"{relative} differs from aria2mano's copy in {differing}"
