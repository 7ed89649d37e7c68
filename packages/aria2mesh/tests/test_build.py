"""Building assets: files, physics checks, caching, sharding and per-object failures."""

from __future__ import annotations

import json
from pathlib import Path

import mujoco
import numpy as np
import pytest
import trimesh
from click.testing import CliRunner

from aria2mesh.assets.build import BuildParams
from aria2mesh.assets.runner import build_scenes, parse_shard
from aria2mesh.cli import main
from aria2mesh.errors import InputError
from aria2mesh.io.scene_source import write_scene_source
from aria2mesh.objects.synth import make_object


def synth_scene(root: Path, picks: list[tuple[str, str, int]], extra: list[dict] | None = None) -> Path:
    scene = root / "scene"
    (scene / "meshes").mkdir(parents=True)
    entries = []
    for category, size, index in picks:
        o = make_object(category, size, index, seed=0)
        o.mesh.export(scene / "meshes" / f"{o.name}.obj")
        entries.append(
            {
                "name": o.name,
                "category": category,
                "size": size,
                "mass_g": o.mass_g,
                "mesh": f"meshes/{o.name}.obj",
            }
        )
    write_scene_source(scene, "scene", entries + (extra or []))
    return scene


@pytest.fixture(scope="module")
def built(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    root = tmp_path_factory.mktemp("build")
    scene = synth_scene(
        root, [("prismatic", "small", 0), ("cylindrical", "medium", 0), ("appendaged", "medium", 0)]
    )
    results = build_scenes([scene], root / "out", BuildParams(), workers=1, progress=False)
    return root / "out" / "scene", results


def test_assets_are_complete_and_valid(built: tuple[Path, dict]) -> None:
    out, results = built
    assert all("error" not in m for m in results["scene"])
    for meta in results["scene"]:
        folder = out / "objects" / meta["name"]
        on_disk = json.loads((folder / "meta.json").read_text())
        assert on_disk["format"] == "hug.object_asset"
        assert on_disk["watertight"]
        visual = trimesh.load(folder / "visual.obj", force="mesh")
        assert visual.is_watertight
        assert abs(visual.volume - meta["volume_m3"]) / meta["volume_m3"] < 1e-6
        assert abs(meta["volume_m3"] / meta["input_volume_m3"] - 1) < 0.05
        for part in meta["files"]:
            if part.startswith("collision/"):
                hull = trimesh.load(folder / part, force="mesh")
                assert hull.is_convex
                assert hull.volume > 0
        model = mujoco.MjModel.from_xml_path(str(folder / "object.xml"))
        assert model.nbody == 2
        assert abs(model.body_mass[1] - meta["mass_kg"]) < 1e-9
        urdf = mujoco.MjModel.from_xml_path(str(folder / "object.urdf"))  # MuJoCo parses URDF too
        assert urdf.ngeom >= 1 + meta["parts"] - 1
        assert meta["settle"]["ok"]
        assert meta["settle"]["drift_after_1s_m"] < 1e-3


def test_mass_properties_match_uniform_density(built: tuple[Path, dict]) -> None:
    _, results = built
    box = next(m for m in results["scene"] if m["name"].startswith(("box", "bar", "slab")))
    x, y, z = box["extents_m"]
    m = box["mass_kg"]
    expected = np.diag([m * (y * y + z * z), m * (x * x + z * z), m * (x * x + y * y)]) / 12
    np.testing.assert_allclose(np.array(box["inertia_kgm2"]), expected, rtol=1e-6, atol=1e-12)
    assert box["com_m"][2] == pytest.approx(z / 2, abs=1e-9)


def test_scene_files(built: tuple[Path, dict]) -> None:
    out, _ = built
    doc = json.loads((out / "scene.json").read_text())
    assert doc["format"] == "hug.scene"
    assert len(doc["objects"]) == 3
    assert doc["table"]["top_z_m"] == 0.0
    model = mujoco.MjModel.from_xml_path(str(out / "scene.xml"))
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, 500)
    assert np.isfinite(data.qpos).all()
    heights = data.xpos[1:, 2]
    assert (np.abs(heights) < 5e-3).all()  # every object rests on the table top


def test_cached_rebuild_is_skipped(built: tuple[Path, dict]) -> None:
    out, _ = built
    scene = out.parents[1] / "scene"
    again = build_scenes([scene], out.parent, BuildParams(), progress=False)
    assert all(m["cached"] for m in again["scene"])


def test_forced_alpha_wrap_keeps_volume(tmp_path: Path) -> None:
    scene = synth_scene(tmp_path, [("cylindrical", "small", 0)])
    doc = json.loads((scene / "scene.json").read_text())
    doc["objects"][0]["repair"] = True
    (scene / "scene.json").write_text(json.dumps(doc))
    meta = build_scenes([scene], tmp_path / "out", BuildParams(sim_check=False), progress=False)["scene"][0]
    assert meta["watertight_method"] == "alpha_wrap"
    source = trimesh.load(scene / doc["objects"][0]["mesh"], force="mesh")
    assert abs(meta["volume_m3"] / source.volume - 1) < 0.05


def test_bad_objects_fail_alone(tmp_path: Path) -> None:
    scene_dir = tmp_path / "scene"
    (scene_dir / "meshes").mkdir(parents=True)
    (scene_dir / "meshes" / "garbage.stl").write_bytes(b"solid x\nthis is not stl\n")
    (scene_dir / "meshes" / "empty.obj").write_text("# nothing\n")
    trimesh.creation.box([0.1, 0.1, 0.0]).export(scene_dir / "meshes" / "flat.obj")
    nm = trimesh.creation.box([0.05, 0.05, 0.05])
    nonmanifold = trimesh.Trimesh(
        np.vstack([nm.vertices, [[0.0, 0.0, 0.1]]]),
        np.vstack([nm.faces, [[nm.faces[0][0], nm.faces[0][1], 8]]]),
        process=False,
    )
    nonmanifold.export(scene_dir / "meshes" / "nonmanifold.obj")
    objects = synth_scene(tmp_path / "good", [("prismatic", "small", 0)])
    good = json.loads((objects / "scene.json").read_text())["objects"][0]
    good["mesh"] = str((objects / good["mesh"]).resolve())
    bad = [
        {
            "name": "missing",
            "category": "prismatic",
            "size": "small",
            "mass_g": 50,
            "mesh": "meshes/nope.obj",
        },
        {
            "name": "garbage",
            "category": "prismatic",
            "size": "small",
            "mass_g": 50,
            "mesh": "meshes/garbage.stl",
        },
        {"name": "empty", "category": "prismatic", "size": "small", "mass_g": 50, "mesh": "meshes/empty.obj"},
        {"name": "flat", "category": "prismatic", "size": "small", "mass_g": 50, "mesh": "meshes/flat.obj"},
        {
            "name": "nonmanifold",
            "category": "prismatic",
            "size": "small",
            "mass_g": 50,
            "mesh": "meshes/nonmanifold.obj",
        },
    ]
    write_scene_source(scene_dir, "scene", [good, *bad])
    results = build_scenes([scene_dir], tmp_path / "out", BuildParams(), progress=False)["scene"]
    by_name = {m["name"]: m for m in results}
    assert "error" not in by_name[good["name"]]
    assert "mesh file not found" in by_name["missing"]["error"]
    assert "garbage.stl" in by_name["garbage"]["error"]
    assert "empty" in by_name["empty"]["error"]
    assert "zero volume" in by_name["flat"]["error"]
    assert "non-manifold" in by_name["nonmanifold"]["error"]
    objects_dir = tmp_path / "out" / "scene" / "objects"
    assert sorted(p.name for p in objects_dir.iterdir()) == [good["name"]]  # nothing half-written
    doc = json.loads((tmp_path / "out" / "scene" / "scene.json").read_text())
    assert len(doc["objects"]) == 1
    assert len(doc["failed"]) == 5


def _object(**changes):
    """An edit of scene.json: its first object with ``changes`` (None removes the key)."""

    def edit(doc: dict) -> None:
        first = doc["objects"][0] | changes
        doc["objects"][0] = {k: v for k, v in first.items() if v is not None}

    return edit


def _scene_key(key: str, value):
    def edit(doc: dict) -> None:
        doc[key] = value(doc) if callable(value) else value

    return edit


@pytest.mark.parametrize(
    "edit,match",
    [
        (_object(mass_g=None), "mass_g: expected a positive mass"),
        (_object(category="weird"), "category: expected one of"),
        (_object(mesh=None), "give either 'mesh' or 'mask_id'"),
        (_object(scale=-2), "objects[0].scale: expected a positive number, got -2"),
        (_object(scale="1"), "objects[0].scale: expected a positive number, got '1'"),
        (_object(mesh=5), "objects[0].mesh: expected a file name, got 5"),
        (_object(xy=[0.1]), "objects[0].xy: expected [x, y] in metres"),
        (_object(repair="yes"), "objects[0].repair: expected true or false"),
        (_object(T_world_object="eye"), "objects[0].T_world_object: expected a finite 4x4 matrix"),
        (
            _scene_key("objects", lambda d: {o["name"]: o for o in d["objects"]}),
            "objects: expected a list of objects",
        ),
        (_scene_key("gravity", [0, 0, 0]), "gravity: expected 3 finite numbers, not all zero"),
    ],
)
def test_scene_file_errors_name_the_field(tmp_path: Path, edit, match: str) -> None:
    scene = synth_scene(tmp_path, [("prismatic", "small", 0)])
    doc = json.loads((scene / "scene.json").read_text())
    edit(doc)
    (scene / "scene.json").write_text(json.dumps(doc))
    result = CliRunner().invoke(main, ["build", str(scene), "-o", str(tmp_path / "out")])
    assert result.exit_code == 2
    assert match in result.output
    assert result.output.startswith("error: ")


@pytest.mark.parametrize(
    "field,value",
    [
        ("scene", "../../escaped"),
        ("scene", "/tmp/absolute"),
        ("object", "."),
        ("object", ".."),
        ("object", "a/b"),
        ("object", ""),
        ("object", 7),
    ],
)
def test_hostile_names_are_refused_before_any_write(tmp_path: Path, field: str, value: object) -> None:
    """Names from scene.json become folders: anything but a plain name is an error naming the
    field, and nothing is written, inside or outside the output folder."""
    scene = synth_scene(tmp_path / "src", [("prismatic", "small", 0)])
    doc = json.loads((scene / "scene.json").read_text())
    if field == "scene":
        doc["name"] = value
    else:
        doc["objects"][0]["name"] = value
    (scene / "scene.json").write_text(json.dumps(doc))
    before = sorted(p for p in tmp_path.rglob("*"))
    result = CliRunner().invoke(main, ["build", str(scene), "-o", str(tmp_path / "run" / "out")])
    assert result.exit_code == 2, result.output
    assert "expected a plain name" in result.output, result.output
    assert result.output.startswith("error: ")
    assert len(result.output.strip().splitlines()) == 1
    assert sorted(p for p in tmp_path.rglob("*")) == before
    assert not Path("/tmp/absolute").exists()


def test_a_hostile_name_in_a_rebuild_keeps_what_was_built(tmp_path: Path) -> None:
    """An object named "." used to move the scene's whole objects/ folder aside: a rebuild into
    a folder that holds a built scene is refused before any write and the built objects stay."""
    scene = synth_scene(tmp_path / "src", [("prismatic", "small", 0)])
    out = tmp_path / "out"
    first = CliRunner().invoke(main, ["build", str(scene), "-o", str(out), "--no-sim-check"])
    assert first.exit_code == 0, first.output
    built = sorted(p.relative_to(out) for p in out.rglob("*"))
    doc = json.loads((scene / "scene.json").read_text())
    doc["objects"].append(dict(doc["objects"][0], name="."))
    (scene / "scene.json").write_text(json.dumps(doc))
    result = CliRunner().invoke(main, ["build", str(scene), "-o", str(out), "--no-sim-check"])
    assert result.exit_code == 2, result.output
    assert "expected a plain name" in result.output, result.output
    assert sorted(p.relative_to(out) for p in out.rglob("*")) == built


def test_shards_partition_the_objects(tmp_path: Path) -> None:
    scene = synth_scene(
        tmp_path, [("prismatic", "small", 0), ("prismatic", "small", 1), ("spheroidal", "small", 0)]
    )
    params = BuildParams(sim_check=False)
    names = []
    for i in range(2):
        res = build_scenes([scene], tmp_path / f"out{i}", params, shard=(i, 2), progress=False)["scene"]
        names.append({m["name"] for m in res})
    assert names[0].isdisjoint(names[1])
    assert len(names[0] | names[1]) == 3
    with pytest.raises(InputError):
        parse_shard("2/2")


def test_implausible_sizes_and_densities_warn_and_fail_with_strict(tmp_path: Path) -> None:
    """A mesh file stored in millimetres (a 10 cm box becomes 100 m), a 1 km one and a 'small'
    label on a 20 cm object warn, name the object and say what to check; --strict fails such
    an object without writing it, and a plausible one builds without a warning."""
    import trimesh

    from aria2mesh.mesh.plausibility import plausibility_warnings

    lemon = plausibility_warnings("lemon", np.array([44.0, 30.0, 30.0]), "small", 0.1, 20.0)
    assert "largest extent 44 m" in lemon[0]
    assert "millimetres" in lemon[0]
    km = plausibility_warnings("km", np.array([1000.0, 5.0, 5.0]), "large", 1.0, 1e4)
    assert "largest extent 1000 m" in km[0]
    blob = plausibility_warnings("blob", np.array([2.0, 2.0, 1.9]), "large", 1.5, 6.2)
    assert any("0.242 kg/m³" in w for w in blob)
    assert (
        "labelled 'small'" in plausibility_warnings("x", np.array([0.21, 0.05, 0.05]), "small", 0.2, 2e-4)[0]
    )
    assert plausibility_warnings("can", np.array([0.066, 0.066, 0.122]), "medium", 0.35, 3.5e-4) == []

    scene = synth_scene(tmp_path, [("prismatic", "small", 0)])
    doc = json.loads((scene / "scene.json").read_text())
    good = doc["objects"][0]["name"]
    in_mm = trimesh.load(scene / doc["objects"][0]["mesh"], force="mesh")
    in_mm.apply_scale(1000.0)  # the same object, its file written in millimetres
    in_mm.export(scene / "meshes" / "huge.obj")
    doc["objects"].append(dict(doc["objects"][0], name="huge", mesh="meshes/huge.obj"))
    (scene / "scene.json").write_text(json.dumps(doc))
    out = tmp_path / "out"
    strict = CliRunner().invoke(main, ["build", str(scene), "-o", str(out), "--no-sim-check", "--strict"])
    assert strict.exit_code == 1
    assert "huge: largest extent" in strict.output
    assert "(strict)" in strict.output
    assert (out / "scene" / "objects" / good / "meta.json").is_file()
    assert not (out / "scene" / "objects" / "huge").exists()
    lenient = CliRunner().invoke(main, ["build", str(scene), "-o", str(out), "--no-sim-check"])
    assert lenient.exit_code == 0
    assert "warning: huge: largest extent" in lenient.output
    meta = json.loads((out / "scene" / "objects" / "huge" / "meta.json").read_text())
    assert meta["warnings"]
    assert "millimetres" in meta["warnings"][0]
    assert json.loads((out / "scene" / "objects" / good / "meta.json").read_text())["warnings"] == []


BUILD_RECORD = ("timings_s", "coacd_cached")  # meta.json keys about the build, not the asset


def test_a_warm_cache_build_writes_the_same_bytes_as_a_cold_one(tmp_path: Path) -> None:
    """Convex decomposition read back from the cache gives byte-identical collision parts and
    every other file (meta.json's file hashes), for a non-convex object that CoACD splits."""
    import shutil

    scene = synth_scene(tmp_path, [("appendaged", "medium", 0)])
    cold, warm = tmp_path / "cold", tmp_path / "warm"
    params = BuildParams(sim_check=False)
    first = build_scenes([scene], cold, params, workers=1, progress=False)["scene"][0]
    shutil.copytree(cold / ".cache", warm / ".cache")
    second = build_scenes([scene], warm, params, workers=1, progress=False)["scene"][0]
    assert not first["coacd_cached"]
    assert second["coacd_cached"]
    assert first["parts"] > 1
    assert second["files"] == first["files"]

    def built(root: Path) -> dict[str, object]:
        """Every file but the cache, scene.xml and scene.json too; of meta.json all but what
        describes the build itself (its timings, whether the cache was hit)."""
        files: dict[str, object] = {}
        for f in sorted(root.rglob("*")):
            if f.is_file() and ".cache" not in f.parts:
                files[str(f.relative_to(root))] = f.read_bytes()
                if f.name == "meta.json":
                    meta = json.loads(f.read_bytes())
                    files[str(f.relative_to(root))] = {k: v for k, v in meta.items() if k not in BUILD_RECORD}
        return files

    assert built(warm) == built(cold)


@pytest.mark.parametrize("sig", ["SIGINT", "SIGKILL"])
def test_a_killed_build_reruns_to_the_same_files(tmp_path: Path, sig: str) -> None:
    """``aria2mesh build`` interrupted (Ctrl-C or kill -9) once its first object is done, in the
    middle of the next one: nothing half-written is left, and the rerun finishes with the same
    files as an uninterrupted build."""
    import signal
    import subprocess
    import sys
    import time

    scene = synth_scene(
        tmp_path, [("prismatic", "small", 0), ("appendaged", "medium", 0), ("cylindrical", "medium", 0)]
    )
    params = BuildParams(sim_check=False)
    reference = {
        m["name"]: m["files"]
        for m in build_scenes([scene], tmp_path / "ref", params, progress=False)["scene"]
    }
    out = tmp_path / "out"
    command = [
        str(Path(sys.executable).parent / "aria2mesh"),
        "build",
        str(scene),
        "-o",
        str(out),
        "--no-sim-check",
    ]
    # SIGINT's default disposition back: a test run started in the background ignores SIGINT
    # and its children would inherit that.
    process = subprocess.Popen(
        command,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 300
    while not list(out.glob("scene/objects/*/meta.json")) and time.monotonic() < deadline:
        time.sleep(0.05)
    process.send_signal(getattr(signal, sig))
    process.wait(timeout=60)
    # SIGKILL always interrupts; a SIGINT that lands while CoACD runs in native code can be held
    # there until the build has finished (exit 0), which must leave a consistent folder too.
    assert process.returncode != 0 or sig == "SIGINT"
    assert not list(out.glob("scene/objects/*.tmp-*")) or sig == "SIGKILL"  # Ctrl-C cleans up at once
    for folder in out.glob("scene/objects/*"):
        if not folder.name.startswith("."):
            assert (folder / "meta.json").is_file(), f"{folder} is half-written"  # only complete objects
    rerun = subprocess.run(command, capture_output=True, text=True, timeout=600)
    assert rerun.returncode == 0, rerun.stderr[-2000:]
    built = {p.parent.name: json.loads(p.read_text())["files"] for p in out.glob("scene/objects/*/meta.json")}
    assert built == reference
    assert [p.name for p in (out / "scene" / "objects").iterdir() if p.name.startswith(".")] == []


def test_repair_auto_wraps_what_fails_the_checks_and_says_so(tmp_path: Path) -> None:
    """A non-manifold mesh (a box with a fin on one of its edges) fails by default, builds with
    --repair auto (alpha-wrapped, its meta.json naming the check it failed), and the other
    objects are built as before (not wrapped, the same fingerprint as without the option)."""
    scene_dir = tmp_path / "scene"
    (scene_dir / "meshes").mkdir(parents=True)
    nm = trimesh.creation.box([0.05, 0.05, 0.05])
    fin = trimesh.Trimesh(
        np.vstack([nm.vertices, [[0.0, 0.0, 0.1]]]),
        np.vstack([nm.faces, [[nm.faces[0][0], nm.faces[0][1], 8]]]),
        process=False,
    )
    fin.export(scene_dir / "meshes" / "fin.obj")
    objects = synth_scene(tmp_path / "good", [("prismatic", "small", 0)])
    good = json.loads((objects / "scene.json").read_text())["objects"][0]
    good["mesh"] = str((objects / good["mesh"]).resolve())
    entry = {"name": "fin", "category": "prismatic", "size": "small", "mass_g": 50, "mesh": "meshes/fin.obj"}
    write_scene_source(scene_dir, "scene", [good, entry])
    never = build_scenes([scene_dir], tmp_path / "never", BuildParams(sim_check=False), progress=False)
    auto = BuildParams(sim_check=False, repair="auto")
    built = {
        m["name"]: m for m in build_scenes([scene_dir], tmp_path / "auto", auto, progress=False)["scene"]
    }
    by_default = {m["name"]: m for m in never["scene"]}
    assert "non-manifold" in by_default["fin"]["error"]
    assert "or build with repair auto" in by_default["fin"]["error"]
    assert built["fin"]["watertight_method"] == "alpha_wrap"
    assert built["fin"]["repaired"].startswith("--repair auto: ")
    assert "non-manifold" in built["fin"]["repaired"]
    assert built[good["name"]]["repaired"] is None
    assert built[good["name"]]["watertight_method"] == "input"
    assert built[good["name"]]["fingerprint"] == by_default[good["name"]]["fingerprint"]
    # Built again without it, the repaired object is not taken from the cache: it fails again.
    again = build_scenes([scene_dir], tmp_path / "auto", BuildParams(sim_check=False), progress=False)
    assert "non-manifold" in {m["name"]: m for m in again["scene"]}["fin"]["error"]
