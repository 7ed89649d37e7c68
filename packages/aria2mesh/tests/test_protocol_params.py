"""bench.json's protocol read back as ProtocolParams: its own output round-trips, keys it lacks keep
their defaults, and a key or value it cannot run is one error naming the key."""

from __future__ import annotations

import json
from dataclasses import asdict

import pytest

from aria2mesh.bench.protocol import ProtocolParams
from aria2mesh.errors import InputError


def test_the_written_protocol_reads_back_and_missing_keys_keep_defaults() -> None:
    written = json.loads(json.dumps(asdict(ProtocolParams(lift_m=0.4))))  # as bench.json holds it
    assert ProtocolParams.from_bench(written, "b") == ProtocolParams(lift_m=0.4)
    assert ProtocolParams.from_bench({"hold_s": 0.2}, "b") == ProtocolParams(hold_s=0.2)
    assert ProtocolParams.from_bench({"table_condim": 4}, "b").table_condim == 4


@pytest.mark.parametrize(
    ("protocol", "says"),
    [
        ({"dropout": 0.1}, "protocol: unknown keys dropout"),
        ({"lift_m": "0.5"}, "protocol.lift_m: expected a finite number"),
        ({"lift_m": float("nan")}, "protocol.lift_m: expected a finite number"),
        ({"hold_s": True}, "protocol.hold_s: expected a finite number"),
        ({"table_half_m": [1.0, 2.0]}, "protocol.table_half_m: expected a list of 3 finite numbers"),
        ({"table_condim": 3.5}, "protocol.table_condim: expected an integer"),
        ([1, 2], "protocol: expected an object"),
    ],
)
def test_a_protocol_it_cannot_run_is_named(protocol, says: str) -> None:
    with pytest.raises(InputError, match=f"^bench.json: {says}"):
        ProtocolParams.from_bench(protocol, "bench.json: protocol")
