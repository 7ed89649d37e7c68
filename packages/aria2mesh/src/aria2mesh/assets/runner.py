"""Running builds over many scenes and objects: discovery, sharding, a process pool."""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from tqdm import tqdm

from aria2mesh.assets.build import BuildParams, safe_build, write_scene
from aria2mesh.errors import InputError
from aria2mesh.io.scene_source import SceneSource, read_scene_source


def parse_shard(shard: str | None) -> tuple[int, int]:
    """'i/n' (0-based) -> (i, n); None -> (0, 1)."""
    if shard is None:
        return 0, 1
    try:
        i, n = (int(v) for v in shard.split("/"))
    except ValueError:
        raise InputError(f"shard: expected i/n with integers, got {shard!r}", param="shard") from None
    if not (n >= 1 and 0 <= i < n):
        raise InputError(f"shard: expected 0 <= i < n, got {shard!r}", param="shard")
    return i, n


def find_scene_dirs(paths: list[Path]) -> list[Path]:
    """Each path is a scene directory (has scene.json) or a folder of scene directories."""
    found: list[Path] = []
    for p in paths:
        if (p / "scene.json").is_file():
            found.append(p)
        elif p.is_dir():
            found += sorted(d for d in p.iterdir() if (d / "scene.json").is_file())
        else:
            raise InputError(f"{p}: not a scene directory (no scene.json) or a folder of them")
    if not found:
        raise InputError(f"{', '.join(map(str, paths))}: no scene directories found")
    return found


def build_scenes(
    scene_dirs: list[Path],
    out: Path,
    params: BuildParams,
    *,
    workers: int = 1,
    shard: tuple[int, int] = (0, 1),
    progress: bool = True,
) -> dict[str, list[dict]]:
    """Build every object of the scenes in this shard; return per-scene lists of meta records.

    Objects are numbered across all scenes in order; shard i/n takes those with index % n == i,
    and writes the scene files of the scenes whose objects it built completely.
    """
    scenes: list[SceneSource] = [read_scene_source(d) for d in scene_dirs]
    jobs = [(s, o) for s in scenes for o in s.objects]
    mine = [job for k, job in enumerate(jobs) if k % shard[1] == shard[0]]
    cache = out / ".cache" / "coacd"
    results: dict[str, list[dict]] = {s.name: [] for s in scenes}
    args = [(o, s, out / s.name / "objects", params, cache) for s, o in mine]
    bar = tqdm(total=len(args), desc="objects", unit="obj", disable=not progress)
    if workers > 1:
        # spawn, not fork: the parent may hold OpenMP/EGL/torch threads that a fork would deadlock on.
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
            futures = [(a[1].name, pool.submit(safe_build, *a)) for a in args]
            for scene_name, fut in futures:
                results[scene_name].append(fut.result())
                bar.update()
    else:
        for a in args:
            results[a[1].name].append(safe_build(*a))
            bar.update()
    bar.close()
    for s in scenes:
        if len(results[s.name]) == len(s.objects):
            write_scene(s, out / s.name, results[s.name])
    return results
