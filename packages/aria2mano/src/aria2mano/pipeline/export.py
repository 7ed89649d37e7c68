"""``aria2mano export``: processed recordings -> the dataset (``hug.dataset`` v1, formats §6).

The entries of each recording come from ``pipeline/entries.py``, the files are written by
``io/dataset.py``. Each job writes its own tar shards and ``index/part-<job>.csv``; ``merge``
assigns ranks and subsets and writes ``index.csv`` and ``dataset.json``. Ranks are video-level:
recordings are ordered by sha256(f"{seed}:{recording}") and entries inside a recording by sha256
of their key, so a subset of whole recordings is a prefix of the next one. A job whose
fingerprint (recordings, reviews, fits, hand and filters) is unchanged is not redone.
"""

from __future__ import annotations

import csv
import hashlib
import json
import multiprocessing
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict
from pathlib import Path

from aria2mano import __version__
from aria2mano.errors import InputError
from aria2mano.hand.canonical import CanonicalHand, save_canonical_hand
from aria2mano.io.atomic import remove_temporaries, write_json
from aria2mano.io.dataset import entry_members, write_index, write_shard
from aria2mano.pipeline.entries import Entry, ExportParams, recording_entries

__all__ = ["ExportParams", "export_job", "merge", "parse_subsets"]


def _entries_of(args: tuple[Path, CanonicalHand, ExportParams]) -> tuple[list[Entry], str]:
    work, hand, p = args
    try:
        return recording_entries(work, hand, p)
    except (InputError, OSError, KeyError, ValueError) as exc:  # one bad recording fails alone
        return [], f"failed: {exc}"


def _job_fingerprint(works: list[Path], hand: CanonicalHand, p: ExportParams) -> str:
    """What the job's output depends on: its recordings' finished stages, the hand, the filters."""
    stamps = []
    for work in works:
        review = work / "review" / "review.json"
        fits = work / "mano_fit" / "status.json"
        stamps.append([work.name, *(f.read_text() if f.exists() else "" for f in (review, fits))])
    text = json.dumps({"works": stamps, "hand": hand.checksum, "params": asdict(p)}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def export_job(
    works: list[Path],
    out: Path,
    hand: CanonicalHand,
    p: ExportParams,
    *,
    job: int = 0,
    workers: int = 1,
    progress: bool = True,
) -> dict:
    """Export one job's recordings into ``shards/part-<job>-*.tar`` and ``index/part-<job>.csv``.

    Recordings are read in a process pool. A job whose summary records the same fingerprint
    (recordings, reviews, fits, hand and filters) and whose shards all exist is not redone."""
    from tqdm import tqdm

    summary_path = out / "index" / f"part-{job:03d}.json"
    for folder in ("shards", "index"):  # what an export of this job killed outright left
        remove_temporaries(out / folder, f"part-{job:03d}")
    fp = _job_fingerprint(works, hand, p)
    if summary_path.exists():
        old = json.loads(summary_path.read_text())
        if old.get("fingerprint") == fp and all((out / s).exists() for s in old.get("shards", [])):
            return {**old, "resumed": True}
    rows, skipped, pending, seq, shards = [], {}, [], 0, []
    jobs = [(w, hand, p) for w in works]
    bar = tqdm(total=len(works), desc="export", unit="rec", disable=not progress)
    pool = (
        ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) if workers > 1 else None
    )
    try:
        results = pool.map(_entries_of, jobs) if pool else map(_entries_of, jobs)
        for k, (entries, reason) in enumerate(results):
            bar.update()
            if not entries:
                skipped[works[k].name] = reason
            pending.extend(entries)
            while len(pending) >= p.shard_entries or (pending and k == len(works) - 1):
                chunk, pending = pending[: p.shard_entries], pending[p.shard_entries :]
                rel = f"shards/part-{job:03d}-{seq:06d}.tar"
                write_shard(
                    out / rel,
                    [entry_members(e.key, e.kind, e.image, e.depth, e.mask, record=e.record) for e in chunk],
                )
                shards.append(rel)
                seq += 1
                for e in chunk:
                    r = e.record
                    rows.append(
                        {
                            "key": e.key,
                            "rank": "",
                            "shard": rel,
                            "recording": r["recording"],
                            "timestamp_ns": r["timestamp_ns"],
                            "frame_index": r["frame_index"],
                            "camera": r["camera"],
                            "camera_kind": r["camera_kind"],
                            "location": r["location"],
                        }
                    )
    finally:
        bar.close()
        if pool:
            pool.shutdown()
    write_index(out / "index" / f"part-{job:03d}.csv", rows)
    summary = {"job": job, "entries": len(rows), "skipped": skipped, "shards": shards, "fingerprint": fp}
    write_json(summary_path, summary, sort_keys=True)
    return summary


def parse_subsets(subsets: str) -> list[int]:
    sizes = []
    for part in filter(None, (s.strip() for s in subsets.split(","))):
        scale = {"k": 1_000, "m": 1_000_000}.get(part[-1].lower(), 1)
        try:
            sizes.append(int(float(part[:-1] if scale > 1 else part) * scale))
        except ValueError:
            raise InputError(
                f"subsets: {part!r}: expected a size like 25k, 1m or 500", param="subsets"
            ) from None
    return sorted(sizes)


def merge(out: Path, hand: CanonicalHand, p: ExportParams, subsets: list[int], name: str) -> dict:
    """Ranks, subsets, ``index.csv``, ``hand.npz`` and ``dataset.json`` from every job's index."""
    for written in ("index.csv", "hand.npz", "dataset.json"):
        remove_temporaries(out, written)
    rows = []
    for part in sorted((out / "index").glob("part-*.csv")):
        with open(part, newline="") as f:
            rows.extend(csv.DictReader(f))
    if not rows:
        raise InputError(f"{out}: no entries to merge (did every recording fail the filters?)")

    def video(rec_id: str) -> str:
        return hashlib.sha256(f"{p.seed}:{rec_id}".encode()).hexdigest()

    rows.sort(key=lambda r: (video(r["recording"]), hashlib.sha256(r["key"].encode()).hexdigest()))
    for rank, r in enumerate(rows):
        r["rank"] = rank
    write_index(out / "index.csv", rows)
    save_canonical_hand(hand, out / "hand.npz")
    # Video-level subsets: whole recordings in rank order, as many as fit in each size.
    per_video: list[tuple[str, int]] = []
    for r in rows:
        if not per_video or per_video[-1][0] != r["recording"]:
            per_video.append((r["recording"], 0))
        per_video[-1] = (per_video[-1][0], per_video[-1][1] + 1)
    subset_docs = []
    for size in subsets:
        total = 0
        for _, count in per_video:
            if total + count > size and total > 0:
                break
            total += count
        subset_docs.append({"name": _size_name(size), "size": total})
    subset_docs.append({"name": "all", "size": len(rows)})
    shards = sorted({r["shard"] for r in rows})
    locations = {r["recording"]: r["location"] for r in rows}
    doc = {
        "format": "hug.dataset",
        "version": 1,
        "name": name,
        "hand": "hand.npz",
        "hand_checksum": hand.checksum,
        "image_size": [p.image_size, p.image_size],
        "index": "index.csv",
        "counts": {
            "entries": len(rows),
            "rgb": sum(r["camera_kind"] == "rgb" for r in rows),
            "gray": sum(r["camera_kind"] == "gray" for r in rows),
            "recordings": len(locations),
            "grasps": len(locations),
            "shards": len(shards),
        },
        "cameras": [
            {"label": c, "kind": k, "entries": sum(r["camera"] == c for r in rows)}
            for c, k in sorted({(r["camera"], r["camera_kind"]) for r in rows})
        ],
        "subsets": subset_docs,
        "shards": [
            {
                "path": s,
                "entries": sum(r["shard"] == s for r in rows),
                "sha256": hashlib.sha256((out / s).read_bytes()).hexdigest(),
            }
            for s in shards
        ],
        "filters": {k: v for k, v in asdict(p).items() if k not in ("shard_entries", "seed", "image_size")},
        "recordings": [
            {"id": k, "location": v, "entries": sum(r["recording"] == k for r in rows)}
            for k, v in sorted(locations.items())
        ],
        "seed": p.seed,
        "created_by": f"aria2mano {__version__}",
        "created_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }
    write_json(out / "dataset.json", doc, sort_keys=True)
    return doc


def _size_name(size: int) -> str:
    for unit, scale in (("m", 1_000_000), ("k", 1_000)):
        if size >= scale and size % scale == 0:
            return f"{size // scale}{unit}"
    return str(size)
