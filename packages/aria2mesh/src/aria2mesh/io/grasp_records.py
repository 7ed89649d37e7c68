"""Reading ``hug.grasp_records`` v1 (docs/formats.md §9): per-grasp outcomes of grasps simulated
outside aria2mesh (``hug sim``'s robot hands), for ``aria2mesh bench score``.

    {"format": "hug.grasp_records", "version": 1, "source": "...", "split": "all",
     "robot": "ability", "title": "...", "grasps": [{record}, ...]}

Each record has the fields of a ``bench eval`` grasp record: ``grasp`` (int), ``object`` (a
benchmark object), ``success`` (bool), ``stage`` (str), ``contact_error_m``,
``intersecting`` (bool), ``penetration_depth_m``, ``miss_distance_m``,
``penetration_volume_pct`` (numbers or null); other fields are kept.
"""

from __future__ import annotations

from pathlib import Path

from aria2mesh.errors import InputError
from aria2mesh.io.headers import read_json

FORMAT, VERSION = "hug.grasp_records", 1
NUMBERS = ("contact_error_m", "penetration_depth_m", "miss_distance_m", "penetration_volume_pct")


def read_grasp_records(path: Path, objects: set[str]) -> tuple[dict, list[dict]]:
    """(header, records) of a records file whose objects are all in ``objects``."""
    doc = read_json(path, FORMAT, VERSION, "hug sim writes one")
    records = doc.get("grasps")
    if not isinstance(records, list):
        raise InputError(f"{path}: grasps: expected a list of records")
    for k, r in enumerate(records):
        where = f"{path}: grasps[{k}]"
        if not isinstance(r, dict):
            raise InputError(f"{where}: expected an object")
        if not isinstance(r.get("grasp"), int) or not isinstance(r.get("stage"), str):
            raise InputError(f"{where}: expected an int 'grasp' and a str 'stage'")
        if r.get("object") not in objects:
            raise InputError(f"{where}.object: {r.get('object')!r} is not an object of the benchmark")
        for key in ("success", "intersecting"):
            if not isinstance(r.get(key), bool):
                raise InputError(f"{where}.{key}: expected true or false")
        for key in NUMBERS:
            if key not in r or not (r[key] is None or isinstance(r[key], int | float)):
                raise InputError(f"{where}.{key}: expected a number or null")
    header = {k: v for k, v in doc.items() if k != "grasps"}
    return header, records
