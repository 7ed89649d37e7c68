"""Is a built object plausible as an everyday graspable object? Checks that catch wrong units and
wrong labels, which otherwise build without complaint (a mesh in millimetres becomes a 44 m
lemon; a merged collection becomes a 2 m "small" blob of 0.24 kg/m³).

Each check gives a warning naming the object, what was measured and what was expected;
``aria2mesh build`` prints them and keeps them in meta.json, and with ``--strict`` an object
with a warning fails instead of being written.
"""

from __future__ import annotations

import numpy as np

GRASPABLE_M = (0.005, 2.0)  # largest extent of anything a hand could grasp
DENSITY_KG_M3 = (20.0, 5000.0)  # expanded foam .. solid steel
# The benchmark's size bins, largest extent in metres (objects.synth uses them to make objects);
# a label is implausible when the object is more than twice outside its bin.
SIZE_BINS_M = {"small": (0.0, 0.10), "medium": (0.10, 0.16), "large": (0.16, 0.32)}
SLACK = 2.0


def plausibility_warnings(
    name: str, extents_m: np.ndarray, size_label: str, mass_kg: float, volume_m3: float
) -> list[str]:
    """The warnings for one object (empty when it looks like a graspable object)."""
    warnings = []
    largest = float(np.max(extents_m))
    lo, hi = GRASPABLE_M
    if largest > hi or largest < lo:
        units = (
            " (a mesh in millimetres? build it with scale 0.001)"
            if lo <= largest / 1000 <= hi
            else " (a mesh in metres given as millimetres? scale 1000)"
            if lo <= largest * 1000 <= hi
            else ""
        )
        warnings.append(
            f"{name}: largest extent {largest:.4g} m, outside {lo * 1000:.0f} mm .. {hi:.0f} m "
            f"of a graspable object{units}"
        )
    elif size_label in SIZE_BINS_M:
        bin_lo, bin_hi = SIZE_BINS_M[size_label]
        if largest > SLACK * bin_hi or largest < bin_lo / SLACK:
            warnings.append(
                f"{name}: labelled {size_label!r} ({bin_lo:.2f}-{bin_hi:.2f} m) but its largest extent "
                f"is {largest:.3f} m"
            )
    density = mass_kg / volume_m3 if volume_m3 > 0 else float("inf")
    if not DENSITY_KG_M3[0] <= density <= DENSITY_KG_M3[1]:
        warnings.append(
            f"{name}: {mass_kg * 1000:.0f} g in {volume_m3 * 1e6:.4g} cm³ is {density:.3g} kg/m³, "
            f"outside {DENSITY_KG_M3[0]:.0f}-{DENSITY_KG_M3[1]:.0f} kg/m³ (wrong mass or units?)"
        )
    return warnings
