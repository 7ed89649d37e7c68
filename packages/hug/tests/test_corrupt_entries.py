"""A dataset entry whose grasp is not finite is never trained on and never skipped in silence:
the stream stops on it, naming the shard and the entry (an entry that is merely unusable, too
few points near the query, is skipped as before)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hug_grasp.data.samples import SampleParams
from hug_grasp.data.stream import GraspStream, StreamParams
from hug_grasp.errors import CorruptEntry


def test_a_nan_grasp_stops_the_stream_naming_shard_and_entry(tmp_path: Path, write_dataset) -> None:
    params = StreamParams(SampleParams(n_points=256), shuffle_buffer=0)
    good = list(GraspStream(write_dataset(tmp_path / "good", [0.0, 0.01]), params))
    assert [s["key"] for s in good] == ["rec/000000", "rec/000001"]
    assert all(np.isfinite(s["target"]).all() for s in good)
    bad = write_dataset(tmp_path / "bad", [0.0, float("nan"), 0.01])
    with pytest.raises(
        CorruptEntry, match=r"bad/shards/000000\.tar: rec/000001: non-finite values in the entry's target"
    ):
        list(GraspStream(bad, params))
