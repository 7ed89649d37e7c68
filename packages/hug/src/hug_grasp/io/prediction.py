"""``hug.prediction`` v1 (docs/formats.md): the JSON summary ``hug predict`` writes beside its
grasps file: the inputs, one row per grasp (wrist, distance to the query point, scores when
ranked), the timings and what made it."""

from __future__ import annotations

from pathlib import Path

from hug_grasp import __version__
from hug_grasp.io.atomic import write_json

FORMAT, VERSION = "hug.prediction", 1


def write_prediction(
    path: Path,
    *,
    frame: Path,
    click: tuple[int, int],
    object_id: str | None,
    query_point_m: list[float],
    ranked: bool,
    meta: dict,
    timing_s: dict[str, float],
    grasps: list[dict],
) -> dict:
    """Write the summary atomically; returns it."""
    doc = {
        "format": FORMAT,
        "version": VERSION,
        "frame": str(frame),
        "click": list(click),
        "object_id": object_id,
        "query_point_m": query_point_m,
        "ranked": ranked,
        **meta,
        "timing_s": {k: round(v, 4) for k, v in timing_s.items()},
        "grasps": grasps,
        "created_by": f"hug {__version__}",
    }
    write_json(path, doc)
    return doc
