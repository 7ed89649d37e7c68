"""The simulation protocol is declared twice, on purpose: aria2mesh's ``ProtocolParams`` (what
``bench.json`` records and ``aria2mesh bench eval`` runs) and hug's ``SimProtocol`` (the numbers
its robot-hand simulations read from the same ``bench.json``; the packages share files, not
code). Every field hug reads has aria2mesh's name and default, and a non-default ``bench.json``
reads the same in both."""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields, make_dataclass

from aria2mesh.bench.protocol import ProtocolParams
from hug_grasp.execution.grasp_sim import SimProtocol


def mismatches(theirs: type, ours: type) -> list[str]:
    """Fields of ``ours`` missing from ``theirs`` or with another default."""
    defaults = {f.name: f.default for f in fields(theirs)}
    out = []
    for f in fields(ours):
        if f.name not in defaults:
            out.append(f"{f.name}: not in {theirs.__name__}")
        elif defaults[f.name] != f.default:  # tuples against tuples, numbers against numbers
            out.append(f"{f.name}: {f.default!r} against {defaults[f.name]!r}")
    return out


def test_hug_reads_aria2mesh_names_and_defaults() -> None:
    assert mismatches(ProtocolParams, SimProtocol) == []


def test_the_detector_sees_a_renamed_or_changed_field() -> None:
    @dataclass(frozen=True)
    class Changed:
        lifted_m: float = 0.2
        lift_height_m: float = 0.5

    found = mismatches(ProtocolParams, Changed)
    assert len(found) == 2
    assert found[0].startswith("lifted_m")
    assert "not in" in found[1]
    same = make_dataclass("Same", [("table_solref", tuple, ProtocolParams().table_solref)])
    assert mismatches(ProtocolParams, same) == []


def test_a_changed_bench_protocol_reads_the_same_in_both() -> None:
    changed = ProtocolParams(
        lifted_m=0.05, table_friction=(0.5, 0.02, 0.001), table_solref=(0.01, 0.8), table_condim=3
    )
    doc = asdict(changed)  # what bench.json holds, after a JSON round trip of its tuples
    doc = {k: list(v) if isinstance(v, tuple) else v for k, v in doc.items()}
    ours = SimProtocol.from_bench(doc)
    for f in fields(SimProtocol):
        assert getattr(ours, f.name) == getattr(changed, f.name), f.name
    assert isinstance(ours.table_condim, int)
    assert ours.table_condim == 3
