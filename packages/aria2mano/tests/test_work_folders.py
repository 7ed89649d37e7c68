"""Which processed recordings a command takes: WORK/<id> folders given one by one or as a WORK
folder, and each job's share of them (``pipeline/work.py``)."""

from __future__ import annotations

from pathlib import Path

import pytest

from aria2mano.errors import InputError
from aria2mano.pipeline.work import find_work_folders, in_shard


def _processed(work: Path, *ids: str) -> list[Path]:
    folders = []
    for rec_id in ids:
        (work / rec_id).mkdir(parents=True)
        (work / rec_id / "source.json").write_text("{}")
        folders.append(work / rec_id)
    return folders


def test_work_folders_are_found_one_by_one_or_in_a_work_folder(tmp_path: Path) -> None:
    a, b = _processed(tmp_path / "w1", "rec_b", "rec_a")
    (c,) = _processed(tmp_path / "w2", "rec_c")
    (tmp_path / "w1" / "not_processed").mkdir()  # no source.json: not a recording's folder
    assert find_work_folders([tmp_path / "w1"]) == [b, a]  # sorted
    assert find_work_folders([c, tmp_path / "w1", a]) == [b, a, c]  # each once
    with pytest.raises(InputError, match=r"empty: no processed recordings \(WORK/<id>/source\.json\)"):
        (tmp_path / "empty").mkdir()
        find_work_folders([tmp_path / "empty", tmp_path / "w1" / "not_processed"])


def test_the_jobs_of_a_shard_take_each_item_exactly_once() -> None:
    items = [f"r{k}" for k in (5, 3, 9, 1, 7, 0, 2)]
    shares = [in_shard(items, (i, 3)) for i in range(3)]
    assert shares[0] == ["r0", "r3", "r9"]  # positions 0, 3, 6 of the sorted items
    assert sorted(x for share in shares for x in share) == sorted(items)
    assert in_shard(items, (0, 1)) == sorted(items)
