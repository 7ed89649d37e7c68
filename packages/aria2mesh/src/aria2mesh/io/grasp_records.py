"""Reading ``hug.grasp_records`` v1 (docs/formats.md §9): per-grasp outcomes of grasps simulated
outside aria2mesh (``hug sim``'s robot hands), for ``aria2mesh bench score``.

    {"format": "hug.grasp_records", "version": 1, "source": "...", "split": "all",
     "robot": "ability", "title": "...", "grasps": [{record}, ...]}

Each record has the fields of a ``bench eval`` grasp record: ``grasp`` (int), ``object`` (a
benchmark object), ``success`` (bool), ``stage`` (str), ``contact_error_m``,
``intersecting`` (bool), ``penetration_depth_m``, ``miss_distance_m``,
``penetration_volume_pct`` (finite numbers or null); other fields are kept. No ``grasp``
appears twice, and the list is not empty.
"""

from __future__ import annotations

import math
from pathlib import Path

from aria2mesh.errors import InputError
from aria2mesh.io.headers import read_json

FORMAT, VERSION = "hug.grasp_records", 1
NUMBERS = ("contact_error_m", "penetration_depth_m", "miss_distance_m", "penetration_volume_pct")


def read_grasp_records(path: Path, objects: set[str]) -> tuple[dict, list[dict]]:
    """(header, records) of a records file whose objects are all in ``objects``."""
    doc = read_json(path, FORMAT, VERSION, "hug sim writes one")
    records = doc.get("grasps")
    if not isinstance(records, list) or not records:
        raise InputError(f"{path}: grasps: expected a non-empty list of records")
    seen: dict[int, int] = {}
    for k, r in enumerate(records):
        where = f"{path}: grasps[{k}]"
        if not isinstance(r, dict):
            raise InputError(f"{where}: expected an object")
        if not isinstance(r.get("grasp"), int) or not isinstance(r.get("stage"), str):
            raise InputError(f"{where}: expected an int 'grasp' and a str 'stage'")
        if r["grasp"] in seen:  # a grasp counted twice would weigh twice in every rate
            raise InputError(
                f"{where}.grasp: {r['grasp']} is also grasps[{seen[r['grasp']]}] (listed twice?)"
            )
        seen[r["grasp"]] = k
        if r.get("object") not in objects:
            raise InputError(f"{where}.object: {r.get('object')!r} is not an object of the benchmark")
        for key in ("success", "intersecting"):
            if not isinstance(r.get(key), bool):
                raise InputError(f"{where}.{key}: expected true or false")
        for key in NUMBERS:
            value = r.get(key, "missing")
            if not (value is None or (isinstance(value, int | float) and math.isfinite(value))):
                raise InputError(f"{where}.{key}: expected a finite number or null, got {value!r}")
    header = {k: v for k, v in doc.items() if k != "grasps"}
    return header, records
