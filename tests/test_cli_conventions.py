"""One convention across the three CLIs, walked command by command: every command and option says
what it does in --help, long option names are lowercase kebab-case, the one-letter names mean
one thing everywhere, and every command answers -h."""

from __future__ import annotations

import re

import click
import pytest
from click.testing import CliRunner

SHORT = {"-o": "output", "-k": "samples", "-h": "help"}  # one meaning each, in every command
LONG = re.compile(r"--[a-z0-9]+(-[a-z0-9]+)*")


def leaf_commands(command: click.Command, path: list[str]):
    if isinstance(command, click.Group):
        for name, sub in command.commands.items():
            yield from leaf_commands(sub, [*path, name])
    else:
        yield path, command


def convention_problems(path: list[str], command: click.Command) -> list[str]:
    """What in one command breaks the convention (module docstring)."""
    where = " ".join(path)
    problems = [] if (command.help or "").strip() else [f"{where}: no help text"]
    for param in command.params:
        if not isinstance(param, click.Option):
            continue
        names = param.opts + param.secondary_opts
        if not (param.help or "").strip():
            problems.append(f"{where} {names[0]}: no help text")
        for name in names:
            if name.startswith("--") and not LONG.fullmatch(name):
                problems.append(f"{where} {name}: expected a lowercase kebab-case name")
            elif not name.startswith("--") and SHORT.get(name) != param.name:
                problems.append(f"{where} {name}: one-letter names are {SHORT}, got it for {param.name}")
    return problems


def all_commands():
    from aria2mano.cli import main as aria2mano
    from aria2mesh.cli import main as aria2mesh
    from hug_grasp.cli import main as hug

    for root, name in ((aria2mano, "aria2mano"), (aria2mesh, "aria2mesh"), (hug, "hug")):
        yield from ((root, path, command) for path, command in leaf_commands(root, [name]))


def test_every_command_follows_the_convention() -> None:
    problems = [p for _, path, command in all_commands() for p in convention_problems(path, command)]
    assert problems == []


def test_every_command_answers_dash_h() -> None:
    for root, path, _ in all_commands():
        result = CliRunner().invoke(root, [*path[1:], "-h"])
        assert result.exit_code == 0, (path, result.output[-500:])
        assert "Usage:" in result.output, (path, result.output[-500:])


@pytest.mark.parametrize(
    ("option", "says"),
    [
        (click.Option(["--T-pose"], help="x"), "lowercase kebab-case"),
        (click.Option(["--workers"]), "no help text"),
        (click.Option(["-o", "--out-dir"], help="x"), "one-letter names"),
    ],
)
def test_the_convention_check_finds_each_kind(option: click.Option, says: str) -> None:
    command = click.Command("demo", params=[option], help="A demo.")
    assert any(says in p for p in convention_problems(["demo"], command))
    assert convention_problems(["demo"], click.Command("demo", help="A demo.")) == []


def groups(command: click.Command, path: list[str]):
    if isinstance(command, click.Group):
        yield path, command
        for name, sub in command.commands.items():
            yield from groups(sub, [*path, name])


def listed(help_text: str, names: list[str]) -> dict[str, int]:
    """How many lines of a group's --help start with each command name (after indentation)."""
    starts = [line.split()[0] for line in help_text.splitlines() if line.startswith("  ") and line.split()]
    return {name: starts.count(name) for name in names}


def test_every_group_lists_each_command_once() -> None:
    from aria2mano.cli import main as aria2mano
    from aria2mesh.cli import main as aria2mesh
    from hug_grasp.cli import main as hug

    for root, name in ((aria2mano, "aria2mano"), (aria2mesh, "aria2mesh"), (hug, "hug")):
        for path, group in groups(root, [name]):
            result = CliRunner().invoke(root, [*path[1:], "--help"])
            assert result.exit_code == 0, path
            counts = listed(result.output, list(group.commands))
            assert counts == dict.fromkeys(group.commands, 1), (path, counts)


def test_the_listing_check_counts_a_command_listed_twice() -> None:
    text = "Usage: x\n\n  train   the model\n\nCommands:\n  train   the model\n  predict   grasps\n"
    assert listed(text, ["train", "predict", "bench"]) == {"train": 2, "predict": 1, "bench": 0}
