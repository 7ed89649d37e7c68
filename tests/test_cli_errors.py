"""Every CLI's error boundary (cli_errors.py): bad output paths, truncated archives and malformed
JSON end in one ``error:`` line and exit code 2, never a traceback, and write nothing."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest


@pytest.fixture(scope="module")
def inputs(tmp_path_factory: pytest.TempPathFactory, cli) -> Path:
    root = tmp_path_factory.mktemp("bad")
    cli("aria2mano", "hand", "export", "-o", str(root / "hand.npz"))
    (root / "a_file").write_text("not a folder")
    (root / "a_folder").mkdir()
    good = (root / "hand.npz").read_bytes()
    (root / "truncated.npz").write_bytes(good[: len(good) // 2])
    (root / "empty.npz").write_bytes(b"")
    (root / "scene").mkdir()
    (root / "scene" / "scene.json").write_text('{"format": "hug.scene", "version": 1, "objects": [')
    (root / "bench").mkdir()
    (root / "bench" / "bench.json").write_text("{not json")
    np.savez(root / "badheader.npz", header=np.array("{not json"), x=np.zeros(3))
    (root / "missing_mesh.xml").write_text(
        '<mujoco><asset><mesh file="nope.obj"/></asset>'
        '<worldbody><geom type="mesh" mesh="nope"/></worldbody></mujoco>'
    )
    (root / "truncated.xml").write_text("<mujoco><worldbody><body>")
    # A dataset whose one shard is missing.
    (root / "ds").mkdir()
    (root / "ds" / "hand.npz").write_bytes(good)
    (root / "ds" / "index.csv").write_text("key,rank,shard\n")
    dataset = {"format": "hug.dataset", "version": 1, "hand": "hand.npz", "index": "index.csv"}
    dataset |= {"subsets": [], "shards": [{"path": "shards/000000.tar"}]}
    (root / "ds" / "dataset.json").write_text(json.dumps(dataset))
    (root / "link_to_ds").symlink_to(root / "ds")
    # Human grasps of another hand than the one a benchmark is built with.
    from aria2mesh.io.grasps import Grasps as MeshGrasps
    from aria2mesh.io.grasps import write_grasps as write_mesh_grasps

    one = np.zeros((1, 3))
    other = MeshGrasps(one, np.eye(3)[None], np.tile(np.eye(3), (1, 15, 1, 1)), np.zeros((1, 21, 3)))
    other.hand_checksum, other.object_id = "f" * 64, np.array(["x"])
    write_mesh_grasps(other, root / "other_hand.grasps.npz")
    (root / "pairs").mkdir()  # synthetic pairs, where a recipe needs human grasps
    (root / "pairs" / "hand.npz").write_bytes(good)
    (root / "pairs" / "dataset.json").write_text(json.dumps(dataset | {"source": "synthetic"}))
    # Grasps retargeted for the WUJI hand (its 20 joints), to be given to the Ability hand.
    from hug_grasp.io.robot_grasps import RobotGrasps, write_robot_grasps
    from hug_grasp.robots.config import load_robot_hand

    wuji = load_robot_hand("wuji").joints
    eye = np.tile(np.eye(4), (1, 1, 1))
    zeros = np.zeros((1, len(wuji)))
    write_robot_grasps(
        root / "wuji.robot_grasps.npz",
        RobotGrasps("wuji", wuji, zeros, zeros, eye, eye, np.zeros((1, 5)), np.ones(1, bool), "world"),
    )
    # A recording whose calibration reference leaves its folder (never read).
    (root / "list_rec").mkdir()
    (root / "list_rec" / "recording.json").write_text("[1, 2]")
    (root / "escaping_rec").mkdir()
    (root / "outside.json").write_text("{}")
    camera = {"label": "camera-rgb", "kind": "rgb", "calibration": "../outside.json"}
    recording = {
        "format": "hug.recording",
        "version": 1,
        "id": "r1",
        "device": "synthetic",
        "cameras": [camera],
    }
    (root / "escaping_rec" / "recording.json").write_text(json.dumps(recording))
    cli("aria2mesh", "objects", "synth", "-o", str(root / "lib"), "--limit", "1", "--per-scene", "1")
    return root


FRAME = str(Path(__file__).resolve().parents[1] / "examples" / "frame.npz")


CASES = {
    "output under a file": ("aria2mano", "hand", "export", "-o", "{root}/a_file/hand.npz"),
    "output is a folder": ("aria2mano", "hand", "export", "-o", "{root}/a_folder"),
    "truncated npz (hug)": ("hug", "hand-info", "{root}/truncated.npz"),
    "empty npz (hug)": ("hug", "hand-info", "{root}/empty.npz"),
    "truncated npz (aria2mesh)": ("aria2mesh", "hand", "info", "{root}/truncated.npz"),
    "malformed scene.json": ("aria2mesh", "build", "{root}/scene", "-o", "{root}/out_build"),
    "malformed bench.json": ("aria2mesh", "bench", "oracle", "--bench", "{root}/bench", "-o", "{root}/out_o"),
    "pairs: malformed bench.json": (
        "aria2mesh",
        "bench",
        "pairs",
        "--bench",
        "{root}/bench",
        "-o",
        "{root}/out_pairs",
    ),
    "retarget output under a file": (
        "hug",
        "retarget",
        "--grasps",
        "{root}/truncated.npz",
        "--robot-hand",
        "ability",
        "--mano",
        "{root}/hand.npz",
        "-o",
        "{root}/a_file/x.npz",
    ),
    # Every writer refuses an output path it cannot use before doing any work.
    "retarget: output is a folder": (
        "hug",
        "retarget",
        "--grasps",
        "{root}/truncated.npz",
        "--robot-hand",
        "ability",
        "--mano",
        "{root}/hand.npz",
        "-o",
        "{root}/a_folder",
    ),
    "retarget: a negative --max-error": (
        "hug",
        "retarget",
        "--grasps",
        "{root}/truncated.npz",
        "--robot-hand",
        "ability",
        "--mano",
        "{root}/hand.npz",
        "--max-error",
        "-1",
        "-o",
        "{root}/out_rt.npz",
    ),
    "predict: output is a file": (
        "hug",
        "predict",
        "--rgbd",
        FRAME,
        "--click",
        "112,98",
        "-o",
        "{root}/a_file",
    ),
    "build: output is a file": ("aria2mesh", "build", "{root}/lib/scene_000", "-o", "{root}/a_file"),
    "build: output under a file": ("aria2mesh", "build", "{root}/lib/scene_000", "-o", "{root}/a_file/x"),
    "export: output is a file": ("aria2mano", "export", "{root}/a_folder", "-o", "{root}/a_file"),
    "bench eval: output is a file": (
        "aria2mesh",
        "bench",
        "eval",
        "--bench",
        "{root}/bench",
        "--grasps",
        "{root}/truncated.npz",
        "-o",
        "{root}/a_file",
    ),
    "train: output is a file": ("hug", "train", "--data", "{root}/ds", "-o", "{root}/a_file"),
    # Archives and models that are not what they claim.
    "npz header not JSON (hug)": ("hug", "hand-info", "{root}/badheader.npz"),
    "npz header not JSON (aria2mesh)": ("aria2mesh", "hand", "info", "{root}/badheader.npz"),
    "train: a shard is missing": (
        "hug",
        "train",
        "--data",
        "{root}/ds",
        "-o",
        "{root}/out_t2",
        "--config",
        "small",
        "--steps",
        "1",
        "--workers",
        "0",
    ),
    "render: a mesh it names is missing": (
        "aria2mesh",
        "render",
        "{root}/missing_mesh.xml",
        "-o",
        "{root}/out_r2",
    ),
    "render: truncated XML": ("aria2mesh", "render", "{root}/truncated.xml", "-o", "{root}/out_r3"),
    # One malformed input for every other command (test_every_command_has_a_bad_input_case).
    "validate: not a recording": ("aria2mano", "validate", "{root}/a_folder"),
    "validate: a calibration outside the recording": ("aria2mano", "validate", "{root}/escaping_rec"),
    "validate: a list where the recording belongs": ("aria2mano", "validate", "{root}/list_rec"),
    "extract: not a VRS file": ("aria2mano", "extract", "{root}/empty.npz", "-o", "{root}/out_x"),
    "process: not a recording": ("aria2mano", "process", "{root}/a_folder", "--work", "{root}/out_w"),
    "review: not a work folder": ("aria2mano", "review", "{root}/a_folder", "--port", "0"),
    "approve: not a work folder": ("aria2mano", "approve", "{root}/a_folder"),
    "frame: not a work folder": ("aria2mano", "frame", "{root}/a_folder", "-o", "{root}/out_f.npz"),
    "export: not a work folder": ("aria2mano", "export", "{root}/a_folder", "-o", "{root}/out_ds"),
    "grasps: not a work folder": ("aria2mano", "grasps", "{root}/a_folder", "-o", "{root}/out_g.npz"),
    "hand show: output under a file": ("aria2mano", "hand", "show", "-o", "{root}/a_file/hand.png"),
    "objects synth: output under a file": ("aria2mesh", "objects", "synth", "-o", "{root}/a_file/objects"),
    "objects import: nothing to import": (
        "aria2mesh",
        "objects",
        "import",
        "{root}/a_folder",
        "-o",
        "{root}/out_i",
    ),
    "render: not MJCF": ("aria2mesh", "render", "{root}/truncated.npz", "-o", "{root}/out_r.png"),
    "bench build: truncated hand": (
        "aria2mesh",
        "bench",
        "build",
        "{root}/a_folder",
        "--mano",
        "{root}/truncated.npz",
        "-o",
        "{root}/out_bb",
    ),
    "bench eval: malformed bench.json": (
        "aria2mesh",
        "bench",
        "eval",
        "--bench",
        "{root}/bench",
        "--grasps",
        "{root}/truncated.npz",
        "-o",
        "{root}/out_be",
    ),
    "bench score: malformed bench.json": (
        "aria2mesh",
        "bench",
        "score",
        "--bench",
        "{root}/bench",
        "--records",
        "{root}/a_file",
        "-o",
        "{root}/out_bs",
    ),
    "bench offset-study: malformed bench.json": (
        "aria2mesh",
        "bench",
        "offset-study",
        "--bench",
        "{root}/bench",
        "-o",
        "{root}/out_os",
    ),
    "bench build: grasps of another hand": (
        "aria2mesh",
        "bench",
        "build",
        "{root}/a_folder",
        "--mano",
        "{root}/hand.npz",
        "--grasps",
        "{root}/other_hand.grasps.npz",
        "-o",
        "{root}/out_bb",
    ),
    "bench offset-study: a NaN offset": (
        "aria2mesh",
        "bench",
        "offset-study",
        "--bench",
        "{root}/bench",
        "--deltas",
        "0,nan",
        "-o",
        "{root}/out_os",
    ),
    "hand bake: truncated hand": ("aria2mesh", "hand", "bake", "{root}/truncated.npz", "-o", "{root}/out_hb"),
    "model-info: unknown config": ("hug", "model-info", "--config", "nope"),
    "usage error: missing option": ("aria2mesh", "bench", "eval", "--bench", "{root}/bench"),
    "train: not a dataset": ("hug", "train", "--data", "{root}/a_folder", "-o", "{root}/out_t"),
    "train: synthetic pairs only where recordings are required": (
        "hug",
        "train",
        "--data",
        "{root}/pairs",
        "--require-source",
        "recordings",
        "-o",
        "{root}/out_t",
    ),
    "predict: truncated frame": ("hug", "predict", "--rgbd", "{root}/truncated.npz", "--click", "1,1"),
    "export-grasps: not a grasps file": (
        "hug",
        "export-grasps",
        "{root}/truncated.npz",
        "-o",
        "{root}/out_m.npz",
    ),
    "bench: malformed bench.json": ("hug", "bench", "--bench", "{root}/bench", "-o", "{root}/out_hbench"),
    "bench: --keep above --samples": (
        "hug",
        "bench",
        "--bench",
        "{root}/bench",
        "-k",
        "2",
        "--keep",
        "3",
        "-o",
        "{root}/out_hkeep",
    ),
    "bench: --verify without --keep": (
        "hug",
        "bench",
        "--bench",
        "{root}/bench",
        "--verify",
        "-o",
        "{root}/out_hverify",
    ),
    "compare: not a results folder": ("hug", "compare", "{root}/a_folder", "{root}/a_folder"),
    "robot-info: unknown hand": ("hug", "robot-info", "{root}/a_file"),
    "sim: malformed bench.json": (
        "hug",
        "sim",
        "--bench",
        "{root}/bench",
        "--robot-hand",
        "ability",
        "--robot-grasps",
        "{root}/truncated.npz",
        "-o",
        "{root}/out_sim",
    ),
    "sim: grasps retargeted for another hand": (
        "hug",
        "sim",
        "--bench",
        "{root}/bench",
        "--robot-hand",
        "ability",
        "--robot-grasps",
        "{root}/wuji.robot_grasps.npz",
        "-o",
        "{root}/out_sim2",
    ),
    "execute: truncated frame": (
        "hug",
        "execute",
        "--rgbd",
        "{root}/truncated.npz",
        "--click",
        "1,1",
        "-o",
        "{root}/out_ex",
    ),
    # An output never goes over an input (cli_errors.overlap_problem): the same file, a folder
    # holding the input, or a folder inside it; checked before anything is read or written.
    "retarget: output is its input": (
        "hug",
        "retarget",
        "--grasps",
        "{root}/truncated.npz",
        "--robot-hand",
        "ability",
        "--mano",
        "{root}/hand.npz",
        "-o",
        "{root}/truncated.npz",
    ),
    "build: output is the source folder": (
        "aria2mesh",
        "build",
        "{root}/lib/scene_000",
        "-o",
        "{root}/lib/scene_000",
    ),
    "build: output holds the source": ("aria2mesh", "build", "{root}/lib/scene_000", "-o", "{root}/lib"),
    "export: output inside the work folder": (
        "aria2mano",
        "export",
        "{root}/a_folder",
        "-o",
        "{root}/a_folder/export",
    ),
    "process: work inside the recording": (
        "aria2mano",
        "process",
        "{root}/a_folder",
        "--work",
        "{root}/a_folder/work",
    ),
    "predict: output through a link to its input": (
        "hug",
        "predict",
        "--rgbd",
        "{root}/link_to_ds/hand.npz",
        "--click",
        "1,1",
        "-o",
        "{root}/ds",
    ),
}
# Batch commands say one line per failing item before the summary line.
BATCH = {
    "validate: not a recording",
    "validate: a list where the recording belongs",
    "process: not a recording",
    "validate: a calibration outside the recording",
}
# What the error line must name (the file or option at fault), where the case is about that.
NAMES = {
    "sim: grasps retargeted for another hand": "retargeted for the wuji hand (20 joints), not for ability",
    "validate: a calibration outside the recording": "calibration: '../outside.json' leaves",
    "validate: a list where the recording belongs": "recording.json: expected a JSON object, got a list",
    "retarget: output is its input": "is the input --grasps",
    "build: output is the source folder": "is the input SCENE_DIRS",
    "build: output holds the source": "holds the input SCENE_DIRS",
    "export: output inside the work folder": "is inside the input WORKS",
    "process: work inside the recording": "--work",
    "predict: output through a link to its input": "holds the input --rgbd",
    "compare: not a results folder": "a_folder/predicted.grasps.npz: not found",
    "pairs: malformed bench.json": "bench/bench.json",
    "output under a file": "a_file",
    "output is a folder": "a_folder",
    "retarget output under a file": "a_file",
    "retarget: output is a folder": "a_folder: is a folder, expected a file name",
    "predict: output is a file": "a_file: is a file, expected a folder",
    "build: output is a file": "a_file: is a file, expected a folder",
    "build: output under a file": "a_file is a file, not a folder",
    "export: output is a file": "a_file: is a file, expected a folder",
    "bench eval: output is a file": "a_file: is a file, expected a folder",
    "train: output is a file": "a_file: is a file, expected a folder",
    "npz header not JSON (hug)": "badheader.npz",
    "npz header not JSON (aria2mesh)": "badheader.npz",
    "train: a shard is missing": "000000.tar",
    "bench offset-study: a NaN offset": "--deltas: expected distinct finite offsets",
    "bench build: grasps of another hand": "but the grasps are of a right hand ffffffffffff",
    "export-grasps: not a grasps file": "truncated.npz: not a readable hug.grasps npz",
    "train: synthetic pairs only where recordings are required": "(synthetic): no dataset from recordings",
    "retarget: a negative --max-error": "--max-error",
    "render: a mesh it names is missing": "missing_mesh.xml",
    "render: truncated XML": "truncated.xml",
    "truncated npz (hug)": "truncated.npz",
    "malformed scene.json": "scene.json",
    "bench: --keep above --samples": "--keep 3: expected 1..2",
    "bench: --verify without --keep": "--verify: needs keep",
}


@pytest.mark.parametrize("case", CASES)
def test_bad_paths_and_archives_fail_in_one_line(case: str, inputs: Path, cli) -> None:
    before = sorted(p.relative_to(inputs) for p in inputs.rglob("*"))
    out = cli(*(a.format(root=inputs) for a in CASES[case]), check=False, timeout=120)
    lines = out.stderr.strip().splitlines()
    assert out.returncode == 2, (case, out.stdout[-1000:], out.stderr[-2000:])
    assert lines, out.stderr
    assert lines[-1].startswith("error: "), out.stderr
    assert "Traceback" not in out.stderr, out.stderr
    assert len(lines) == 1 or case in BATCH, out.stderr
    named = out.stdout + out.stderr if case in BATCH else lines[-1]  # batches name the item in its own line
    assert NAMES.get(case, "") in named, named
    # Nothing written, except inside a command's own output root (out_*), and nothing half-written there.
    after = sorted(p.relative_to(inputs) for p in inputs.rglob("*"))
    new = [p for p in after if p not in before]
    assert all(p.parts[0].startswith("out_") for p in new), new
    assert not [p for p in new if ".tmp" in p.name], new


def test_every_command_has_a_bad_input_case() -> None:
    from aria2mano.cli import main as aria2mano
    from aria2mesh.cli import main as aria2mesh
    from hug_grasp.cli import main as hug

    commands = {
        name
        for root, top in ((aria2mano, "aria2mano"), (aria2mesh, "aria2mesh"), (hug, "hug"))
        for name, _ in _leaf_commands(root, [top])
    }
    covered = {" ".join(a for a in args if not a.startswith(("-", "{"))) for args in CASES.values()}
    missing = sorted(c for c in commands if not any(k == c or k.startswith(c + " ") for k in covered))
    assert missing == []


def test_a_bug_says_it_is_one(tmp_path: Path) -> None:
    """Anything unanticipated keeps its traceback and a last line that calls it a bug (exit 1)."""
    import click
    from click.testing import CliRunner

    from aria2mesh.cli_errors import reports_input_errors

    @click.command()
    @reports_input_errors
    def broken() -> None:
        json.dumps(object())  # TypeError: a bug, not bad input

    result = CliRunner().invoke(broken, [])
    assert result.exit_code == 1
    assert "a bug in aria2mesh" in result.output


def _leaf_commands(group, path: list[str]):
    import click

    if isinstance(group, click.Group):
        for name, sub in group.commands.items():
            yield from _leaf_commands(sub, [*path, name])
    else:
        yield " ".join(path), group


def test_every_numeric_option_has_a_range() -> None:
    """A number out of range is a one-line usage error at the prompt, not a traceback (or a
    silently wrong run) deep inside: every int/float option of the three CLIs declares its range."""
    import click

    from aria2mano.cli import main as aria2mano
    from aria2mesh.cli import main as aria2mesh
    from hug_grasp.cli import main as hug

    unranged = [
        f"{name} {param.opts[0]}"
        for root, top in ((aria2mano, "aria2mano"), (aria2mesh, "aria2mesh"), (hug, "hug"))
        for name, command in _leaf_commands(root, [top])
        for param in command.params
        if isinstance(param.type, click.types.IntParamType | click.types.FloatParamType)
        and not isinstance(param.type, click.IntRange | click.FloatRange)
    ]
    assert unranged == []


@pytest.mark.parametrize("package", ["aria2mano", "aria2mesh", "hug_grasp"])
def test_output_paths_are_checked_before_any_work(package: str, tmp_path: Path) -> None:
    """``output_problem`` (the check behind every ``-o``) in each package's copy: the wrong kind
    of thing in the way, a file among the parents, a read-only parent."""
    import importlib
    import os

    output_problem = importlib.import_module(f"{package}.cli_errors").output_problem
    (tmp_path / "file").write_text("x")
    (tmp_path / "folder").mkdir()
    assert output_problem(tmp_path / "file", folder=True) == "is a file, expected a folder"
    assert output_problem(tmp_path / "folder", folder=False) == "is a folder, expected a file name"
    assert (
        output_problem(tmp_path / "file" / "a" / "b", folder=True)
        == f"{tmp_path / 'file'} is a file, not a folder"
    )
    assert output_problem(tmp_path / "folder", folder=True) is None
    assert output_problem(tmp_path / "new" / "deeper" / "x.npz", folder=False) is None
    if os.geteuid() != 0:  # root may write anywhere
        (tmp_path / "folder").chmod(0o555)
        try:
            assert (
                output_problem(tmp_path / "folder" / "x", folder=True)
                == f"{tmp_path / 'folder'} is not writable"
            )
        finally:
            (tmp_path / "folder").chmod(0o755)


def test_review_on_a_port_in_use_is_one_line(tmp_path: Path, cli) -> None:
    import socket

    (tmp_path / "work" / "r1").mkdir(parents=True)
    (tmp_path / "work" / "r1" / "source.json").write_text('{"recording": "x"}')
    with socket.socket() as held:
        held.bind(("127.0.0.1", 0))
        held.listen()
        port = held.getsockname()[1]
        out = cli("aria2mano", "review", str(tmp_path / "work"), "--port", str(port), check=False, timeout=60)
    lines = out.stderr.strip().splitlines()
    assert out.returncode == 2
    assert len(lines) == 1
    assert lines[0].startswith(f"error: --port {port}: cannot serve")


@pytest.mark.parametrize("package", ["aria2mano", "aria2mesh", "hug_grasp"])
def test_an_output_over_an_input_is_found(package: str, tmp_path: Path) -> None:
    """``overlap_problem`` in each package's copy: the same path, an output holding an input or
    inside one, through a symlink, among repeated inputs; separate or sibling paths pass."""
    import importlib

    import click

    errors = importlib.import_module(f"{package}.cli_errors")

    @click.command()
    @click.argument("sources", nargs=-1, type=click.Path(path_type=Path))
    @click.option("--grasps", type=click.Path(path_type=Path))
    @click.option("-o", "--output", type=errors.OutputPath(folder=True))
    def command(sources, grasps, output) -> None: ...

    (tmp_path / "data" / "scene").mkdir(parents=True)
    (tmp_path / "link").symlink_to(tmp_path / "data")

    def problem(output, grasps=None, sources=()):
        return errors.overlap_problem(command, {"output": output, "grasps": grasps, "sources": sources})

    data = tmp_path / "data"
    assert problem(data / "g.npz", grasps=data / "g.npz") == (
        f"--output {data / 'g.npz'}: is the input --grasps {data / 'g.npz'}; "
        "an output never goes over an input, choose another output path"
    )
    assert "holds the input SOURCES" in problem(data, sources=(tmp_path / "other", data / "scene"))
    assert "is inside the input --grasps" in problem(data / "scene" / "out", grasps=data)
    assert "holds the input --grasps" in problem(tmp_path / "link", grasps=data / "scene")
    assert problem(tmp_path / "out", grasps=data / "g.npz", sources=(data / "scene",)) is None
    assert problem(data / "scene2", grasps=data / "scene") is None  # a sibling sharing a prefix
    assert problem(None, grasps=data) is None

    @click.command()
    @click.option("--grasps", type=click.Path(path_type=Path))
    @click.option("--mano", type=click.Path(path_type=Path))
    @click.option("-o", "--output", type=errors.OutputPath(folder=True, beside=("grasps",)))
    def scores(grasps, mano, output) -> None: ...

    def beside(output, grasps, mano=None):
        return errors.overlap_problem(scores, {"output": output, "grasps": grasps, "mano": mano})

    assert beside(data, data / "g.npz") is None  # written beside the grasps it scores
    assert "is the input --grasps" in beside(data / "g.npz", data / "g.npz")  # never over them
    assert "holds the input --mano" in beside(data, data / "g.npz", mano=data / "hand.npz")


@pytest.mark.parametrize("package", ["aria2mano", "aria2mesh", "hug_grasp"])
def test_ctrl_c_is_one_line_and_exit_130(package: str, capsys: pytest.CaptureFixture) -> None:
    import importlib

    import click

    errors = importlib.import_module(f"{package}.cli_errors")

    @click.group(cls=errors.OneLineGroup)
    def group() -> None: ...

    @group.command()
    @errors.reports_input_errors
    def work() -> None:
        raise KeyboardInterrupt

    @group.command()
    def decline() -> None:
        raise click.Abort  # a declined prompt: click's own abort, not an interrupt

    with pytest.raises(SystemExit) as exit_info:
        group.main(["work"], prog_name="tool")
    assert exit_info.value.code == 130
    assert capsys.readouterr().err.strip().splitlines() == ["error: interrupted"]
    with pytest.raises(SystemExit) as exit_info:
        group.main(["decline"], prog_name="tool")
    assert exit_info.value.code == 1


def test_a_reader_that_leaves_early_gets_no_traceback() -> None:
    """``hug robot-info ability | head -1``: the pipe closes after a line; the command ends
    quietly instead of printing a BrokenPipeError traceback as a bug."""
    import subprocess
    import sys

    hug = Path(sys.executable).parent / "hug"
    out = subprocess.run(
        ["bash", "-c", f"'{hug}' robot-info ability | head -1"], capture_output=True, text=True, timeout=120
    )
    assert out.stdout.count("\n") == 1, out.stderr
    assert "Traceback" not in out.stderr, out.stderr
    assert "bug" not in out.stderr, out.stderr
