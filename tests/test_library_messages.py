"""Library code says what is wrong in terms of its own parameters, files and fields, never a CLI
flag: ``keep 0: expected 1..16``, not ``--keep 0: ...``. The library is called from Python too,
and from commands whose flag for a value has another name, or none. A command's error boundary
(``cli_errors.by_flag``) puts its flag in place of the parameter an ``InputError(..., param=)``
starts with, so ``hug bench --keep 0`` still says ``error: --keep 0: ...``.

What is checked is the text of the messages (``raise SomeError(...)``, ``warnings.warn``,
``click.echo``, ``print`` and logging calls) in every module under packages/*/src outside
``cli/`` and ``cli_errors.py``; docstrings, comments, provenance written into files and the
argv lists handed to other commands are not messages and may name flags. A message built into
a variable first is not seen."""

from __future__ import annotations

import ast
import importlib
import re
from pathlib import Path

import click
import pytest
from click.testing import CliRunner

ROOT = Path(__file__).resolve().parents[1]
SOURCES = sorted((ROOT / "packages").glob("*/src"))
FLAG = re.compile(r"(?<![\w-])--[a-z][a-z0-9-]*")
LOG_METHODS = {"debug", "info", "warning", "warn", "error", "exception", "critical", "log"}
PACKAGES = ["aria2mano", "aria2mesh", "hug_grasp"]


def _is_message_call(call: ast.Call) -> bool:
    """Whether ``call`` says something to a person: warnings.warn, click.echo/secho, print, or
    a logger's (``logging.x``, ``logger.x``, ``log.x``, ``LOG.x``) message method."""
    func = call.func
    if isinstance(func, ast.Name):
        return func.id in ("warn", "echo", "secho", "print")
    if not isinstance(func, ast.Attribute) or not isinstance(func.value, ast.Name):
        return False
    owner, name = func.value.id, func.attr
    if owner == "warnings":
        return name == "warn"
    if owner == "click":
        return name in ("echo", "secho")
    return name in LOG_METHODS and (owner == "logging" or "log" in owner.lower())


def _render(node: ast.JoinedStr) -> str:
    """An f-string's text, each replacement field as its source (``{v!r}``)."""
    text = ""
    for part in node.values:
        if isinstance(part, ast.FormattedValue):
            conversion = f"!{chr(part.conversion)}" if part.conversion != -1 else ""
            spec = f":{_render(part.format_spec)}" if part.format_spec is not None else ""
            text += "{" + ast.unparse(part.value) + conversion + spec + "}"
        else:
            text += part.value
    return text


def _texts(node: ast.AST):
    """(line, text) of every string and f-string in ``node``, skipping list, tuple and set
    literals (argv handed to another command, not a message)."""
    if isinstance(node, ast.List | ast.Tuple | ast.Set):
        return
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        yield node.lineno, node.value
    elif isinstance(node, ast.JoinedStr):
        yield node.lineno, _render(node)
    else:
        for child in ast.iter_child_nodes(node):
            yield from _texts(child)


def flagged_messages(source: str, where: str) -> list[str]:
    """``where:line text`` for each message text in ``source`` (the arguments of ``raise
    SomeError(...)`` and of message calls, ``_is_message_call``) that names a CLI flag."""
    calls = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Raise) and isinstance(node.exc, ast.Call):
            calls.append(node.exc)
        elif isinstance(node, ast.Call) and _is_message_call(node):
            calls.append(node)
    found = []
    for call in calls:
        for arg in [*call.args, *(k.value for k in call.keywords)]:
            found += [f"{where}:{line} {text}" for line, text in _texts(arg) if FLAG.search(text)]
    return sorted(set(found), key=lambda hit: int(hit.split(":")[1].split(" ")[0]))


def library_modules() -> list[Path]:
    return [
        path
        for src in SOURCES
        for path in sorted(src.rglob("*.py"))
        if "cli" not in path.relative_to(src).parts[1:-1] and path.name != "cli_errors.py"
    ]


def test_the_detector_finds_flags_in_messages_only() -> None:
    source = (
        "def f(v, argv):\n"
        '    """A docstring naming --doc."""\n'
        "    # a comment naming --comment\n"
        '    run(["hug", "bench", "--argv", str(v)])\n'
        "    if v:\n"
        '        raise InputError(f"--x {v!r:>4}: bad")\n'
        '    warnings.warn("see --warned")\n'
        '    click.echo(f"{v}: " + "try --echoed", err=True)\n'
        '    logger.warning("%s: --logged", v)\n'
        '    raise InputError(f"x {v}: bad", param="x")\n'
        '    raise CalledProcessError(1, ["hug", "--in-argv"])\n'
        '    raise InputError("a-b--c and x--y are not flags")\n'
    )
    assert flagged_messages(source, "m.py") == [
        "m.py:6 --x {v!r:>4}: bad",
        "m.py:7 see --warned",
        "m.py:8 try --echoed",
        "m.py:9 %s: --logged",
    ]


def test_the_library_modules_are_found() -> None:
    modules = {str(p.relative_to(ROOT)) for p in library_modules()}
    assert "packages/hug/src/hug_grasp/evaluation/bench.py" in modules
    assert "packages/aria2mano/src/aria2mano/review/server.py" in modules
    assert not [m for m in modules if "/cli/" in m or m.endswith("cli_errors.py")]


def test_library_messages_name_no_cli_flag() -> None:
    found = [
        hit
        for path in library_modules()
        for hit in flagged_messages(path.read_text(), str(path.relative_to(ROOT)))
    ]
    assert found == []


def _command(cli_errors, error: Exception) -> click.Command:
    @click.command()
    @click.option("--keep", type=click.IntRange(0), default=None, help="Keep this many.")
    @click.option("--click", "click_uv", default=None, help="A pixel.")
    @cli_errors.reports_input_errors
    def command(keep, click_uv) -> None:
        raise error

    return command


@pytest.mark.parametrize("package", PACKAGES)
@pytest.mark.parametrize(
    ("message", "param", "printed"),
    [
        ("keep 0: expected at least 1", "keep", "error: --keep 0: expected at least 1"),
        ("other 3: bad", "other", "error: other 3: bad"),  # no option of that name: as it is
        ("click 3,4: outside the image", "click", "error: --click 3,4: outside the image"),  # by its flag
        ("keep 0: expected at least 1", None, "error: keep 0: expected at least 1"),  # no param
    ],
)
def test_the_boundary_puts_the_flag_for_the_parameter(
    package: str, message: str, param: str | None, printed: str
) -> None:
    """``by_flag`` in each package's copy, through a command: the leading parameter name becomes
    the command's flag for it (matched by parameter name, else by the long flag's spelling),
    exit code 2, one line."""
    errors = importlib.import_module(f"{package}.errors")
    cli_errors = importlib.import_module(f"{package}.cli_errors")
    result = CliRunner().invoke(_command(cli_errors, errors.InputError(message, param=param)), [])
    assert result.exit_code == 2, result.output
    assert result.output.strip().splitlines() == [printed]


@pytest.mark.parametrize("package", PACKAGES)
def test_by_flag_without_a_command_leaves_the_message(package: str) -> None:
    by_flag = importlib.import_module(f"{package}.cli_errors").by_flag
    assert by_flag("keep 0: expected at least 1", "keep", None) == "keep 0: expected at least 1"
    assert by_flag("keep 0: expected at least 1", None, click.Command("c")) == "keep 0: expected at least 1"


@pytest.mark.parametrize("package", PACKAGES)
def test_an_input_error_starts_with_its_parameter(package: str) -> None:
    InputError = importlib.import_module(f"{package}.errors").InputError
    assert InputError("keep 0: bad", param="keep").param == "keep"
    assert InputError("x: bad").param is None
    with pytest.raises(ValueError, match="must start with its name"):
        InputError("x: bad", param="y")
