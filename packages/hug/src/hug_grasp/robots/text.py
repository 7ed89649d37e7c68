"""Numbers as XML attribute text, the way the MJCF and URDF writers want them."""

from __future__ import annotations


def numbers(values) -> str:
    """Space-separated, 9 significant digits (float64 round trips to below a micrometre)."""
    return " ".join(f"{float(v):.9g}" for v in values)
