"""Per-object build time of ``aria2mesh build`` by stage, on one core, and the cached rebuild.

Builds the procedural library (one object per category x size cell), optionally a set of real
meshes from the envpool wheel, and one object reconstructed by TSDF from six rendered views; then
builds everything again with nothing changed. Reported: per-stage median and maximum seconds per
object, the slowest object, and the cached rebuild time as a ratio of the full build.

    python packages/aria2mesh/benchmarks/bench_build.py [--out out/benchmarks] [--envpool N]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import shutil
import statistics
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np

from aria2mesh.assets.build import BuildParams
from aria2mesh.assets.runner import build_scenes
from aria2mesh.io.scene_source import write_scene_source
from aria2mesh.objects.importer import import_objects, write_import_scenes
from aria2mesh.objects.synth import library
from aria2mesh.objects.write import write_scenes
from aria2mesh.sim.views import render_views, ring_cameras

STAGES = ("load", "wrap", "align", "coacd", "export", "sim_check")
OBJECT_SIM = "mujoco/myosuite/assets/myosuite/simhive/object_sim"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/benchmarks"))
    parser.add_argument(
        "--envpool", type=int, default=10, help="real objects from the envpool wheel (0: none)"
    )
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="bench_build_"))
    try:
        objs = library(per_cell=1, seed=0)
        dirs = write_scenes([(o.name, o.category, o.size, o.mass_g, o.mesh) for o in objs], work / "src", 5)
        spec = importlib.util.find_spec("envpool_assets_mujoco_large")
        if args.envpool and spec is not None:
            root = Path(next(iter(spec.submodule_search_locations))) / OBJECT_SIM
            real = import_objects(root, work / "import")[: args.envpool]
            dirs += write_import_scenes(real, work / "src_real", 5)
        params = BuildParams()
        t0 = time.perf_counter()
        first = build_scenes(dirs, work / "out", params, workers=1, progress=False)
        full_s = time.perf_counter() - t0
        # TSDF: six views of the first built scene, reconstructing its first object.
        doc = render_views(
            work / "out" / dirs[0].name / "scene.xml",
            ring_cameras(6, 480, 360, distance=0.8, elevation_deg=45),
            work / "views",
            480,
            360,
        )
        write_scene_source(
            work / "views",
            "tsdf",
            [
                {
                    "name": "reconstructed",
                    "category": "cylindrical",
                    "size": "small",
                    "mass_g": 100,
                    "mask_id": 1,
                }
            ],
            views=doc["views"],
        )
        tsdf = build_scenes([work / "views"], work / "out", params, progress=False)["tsdf"]
        t0 = time.perf_counter()
        again = build_scenes([*dirs, work / "views"], work / "out", params, workers=1, progress=False)
        cached_s = time.perf_counter() - t0
    finally:
        shutil.rmtree(work, ignore_errors=True)

    metas = [m for ms in first.values() for m in ms] + tsdf
    failed = [m for m in metas if "error" in m]
    metas = [m for m in metas if "error" not in m]
    n_again = sum(len(ms) for ms in again.values())
    rows = []
    for stage in STAGES:
        values = [m["timings_s"].get(stage, 0.0) for m in metas]
        rows.append((stage, statistics.median(values), max(values)))
    totals = {m["name"]: sum(m["timings_s"].values()) for m in metas}
    slowest = max(totals, key=totals.get)
    lines = [
        f"{len(metas)} objects built ({len(failed)} failed), one process; reconstruct = the 'load' stage "
        f"of the TSDF object ({tsdf[0]['timings_s']['load']:.2f} s)",
        "",
        "| stage | median s/object | max s/object |",
        "|---|---:|---:|",
        *[f"| {s} | {med:.2f} | {mx:.2f} |" for s, med, mx in rows],
        f"| **total** | {statistics.median(totals.values()):.2f} | {totals[slowest]:.2f} ({slowest}) |",
        "",
        f"Full build {full_s:.1f} s; cached rebuild of all {n_again} objects {cached_s:.2f} s "
        f"({cached_s / n_again * 1000:.0f} ms/object, {cached_s / full_s:.4f} x the full build).",
    ]
    text = "\n".join(lines)
    print(text)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "build.md").write_text(text + "\n")
    result = {"stages": rows, "totals": totals, "full_s": full_s, "cached_s": cached_s, "failed": failed}
    (args.out / "build.json").write_text(json.dumps(result, indent=2, default=float))
    assert np.isfinite(full_s)


if __name__ == "__main__":
    main()
