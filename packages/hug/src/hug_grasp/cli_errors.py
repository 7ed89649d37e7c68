"""The one error boundary of the package's commands: an anticipated failure is printed as one
line, ``error: <file or field>: <what was expected>``, with exit code 2.

Anticipated: ``InputError`` (bad input, named by its file or field), an ``OSError`` on a file
(an output path that is a folder, a read-only folder, a missing file), a truncated or foreign
archive (``BadZipFile``, ``EOFError``) and malformed JSON. Anything else is a bug: its traceback
is printed with a last line that says so, exit code 1. Usage errors found by click itself (a
missing option, a value out of its range or choices) are one ``error:`` line too
(``OneLineGroup``, the top-level group's class), and so is an output path that cannot be
written, checked before any work starts (``OutputPath``, the type of every ``-o``), and an
output that would go over an input (``overlap_problem``: the same path, a folder holding an
input, or a path inside an input, symlinks resolved). Ctrl-C prints one line, exit code 130.
"""

from __future__ import annotations

import functools
import json
import os
import sys
import traceback
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click

from hug_grasp import __version__
from hug_grasp.errors import InputError

PACKAGE = __name__.split(".")[0]


class CliError(click.ClickException):
    """Printed as one line, ``error: <file or field>: <what was expected>``, exit code 2."""

    exit_code = 2

    def show(self, file=None) -> None:
        click.echo(f"error: {self.format_message()}", err=True, file=file)


def describe(exc: BaseException, command: click.Command | None = None) -> str | None:
    """The one-line message of an anticipated failure, or None for a bug; an ``InputError``
    about a library parameter named by ``command``'s flag for it (:func:`by_flag`)."""
    if isinstance(exc, InputError):
        return by_flag(str(exc), getattr(exc, "param", None), command)
    if isinstance(exc, OSError) and exc.filename is not None:
        return f"{exc.filename}: {exc.strerror or exc}"
    if isinstance(exc, zipfile.BadZipFile | EOFError):
        return f"not a readable archive, truncated or not an npz/zip file ({exc})"
    if isinstance(exc, json.JSONDecodeError):
        return f"malformed JSON ({exc})"
    return None


def by_flag(message: str, param: str | None, command: click.Command | None) -> str:
    """``message`` (about the library parameter ``param``, whose name starts it) with that name
    replaced by ``command``'s option of the same parameter name (its longest flag): the library
    says ``keep 0: ...``, ``hug bench`` says ``--keep 0: ...``. Failing that, by the option whose
    long flag spells the name (``click`` is ``--click``, whose parameter is ``click_uv``).
    Unchanged when there is no such option (the command passes the value under another name, or
    not from a flag)."""
    if param is None or command is None:
        return message
    options = [option for option in command.params if isinstance(option, click.Option)]
    for option in options:
        if option.name == param:
            return max(option.opts, key=len) + message[len(param) :]
    for option in options:
        for flag in option.opts:
            if flag.startswith("--") and flag[2:].replace("-", "_") == param:
                return flag + message[len(param) :]
    return message


def reports_input_errors(fn: Callable[..., Any]) -> Callable[..., Any]:
    """Decorate a command: an anticipated failure becomes a one-line ``CliError`` (exit 2), a bug
    a traceback that says it is one (exit 1)."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        ctx = click.get_current_context(silent=True)
        if ctx is not None:
            problem = overlap_problem(ctx.command, kwargs)
            if problem is not None:
                raise CliError(problem)
        try:
            return fn(*args, **kwargs)
        except (click.exceptions.ClickException, click.exceptions.Exit, click.exceptions.Abort):
            raise
        except BrokenPipeError:  # the reader of stdout left (| head): quiet, as other tools are
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            raise SystemExit(141) from None
        except Exception as exc:
            message = describe(exc, ctx.command if ctx is not None else None)
            if message is not None:
                raise CliError(message) from None
            traceback.print_exc()
            click.echo(
                f"error: an unexpected failure, a bug in {PACKAGE} {__version__}: please report it with "
                "the traceback above and the command line",
                err=True,
            )
            raise SystemExit(1) from None

    return wrapper


def output_problem(path: Path, folder: bool) -> str | None:
    """Why ``path`` cannot take a command's output (a folder when ``folder``, else a file), or
    None: the wrong kind of thing already there, a file among its parents, or a parent that is
    not writable."""
    if folder and path.exists() and not path.is_dir():
        return "is a file, expected a folder"
    if not folder and path.is_dir():
        return "is a folder, expected a file name"
    parent = path.absolute().parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        return f"{parent} is a file, not a folder"
    if not os.access(parent, os.W_OK | os.X_OK):
        return f"{parent} is not writable"
    return None


def _paths(value: Any) -> list[Path]:
    values = value if isinstance(value, list | tuple) else [value]
    return [Path(v) for v in values if isinstance(v, str | os.PathLike) and str(v) not in ("", "-")]


def _flag(param: click.Parameter) -> str:
    return max(param.opts, key=len) if isinstance(param, click.Option) else param.human_readable_name


def overlap_problem(command: click.Command, values: dict[str, Any]) -> str | None:
    """Why the outputs of ``command`` (its ``OutputPath`` parameters) would go over its inputs
    (its other path parameters), given the parsed ``values`` by parameter name, or None.

    Refused: an output that is an input, holds one, or lies inside one (paths resolved, symlinks
    followed, whether or not they exist yet): writing it could replace or delete what is read.
    An output folder may hold the inputs its ``OutputPath.beside`` names: the command writes its
    files beside them (``bench eval`` scores the grasps file of the folder it writes into)."""
    outputs, inputs = [], []
    for param in command.params:
        kind = param.type if isinstance(param.type, click.Path) else getattr(param.type, "item_type", None)
        if isinstance(kind, click.Path):
            side = outputs if isinstance(kind, OutputPath) else inputs
            side += [(param, path, path.resolve()) for path in _paths(values.get(param.name))]
    for out_param, out, out_real in outputs:
        for in_param, source, in_real in inputs:
            if out_real == in_real:
                how = "is"
            elif out_real in in_real.parents:
                if in_param.name in out_param.type.beside:
                    continue
                how = "holds"
            elif in_real in out_real.parents:
                how = "is inside"
            else:
                continue
            return (
                f"{_flag(out_param)} {out}: {how} the input {_flag(in_param)} {source}; "
                "an output never goes over an input, choose another output path"
            )
    return None


class OutputPath(click.Path):
    """An output path (a folder when ``folder``, else a file), refused as a usage error before
    the command does any work when ``output_problem`` finds one. ``beside``: the parameters
    whose inputs the output folder may hold (``overlap_problem``)."""

    def __init__(self, folder: bool, *, beside: tuple[str, ...] = ()) -> None:
        super().__init__(path_type=Path)
        self.folder = folder
        self.beside = beside

    def convert(self, value, param, ctx):
        path = super().convert(value, param, ctx)
        assert isinstance(path, Path)  # path_type=Path
        problem = output_problem(path, self.folder)
        if problem is not None:
            self.fail(f"{path}: {problem}", param, ctx)
        return path


class OneLineGroup(click.Group):
    """A command group whose usage errors print as ``error: <message> (see '<command> --help')``
    with exit code 2, instead of click's usage block. Its help lists the commands once, in the
    order they were added, each with its whole ``short_help`` (click's default sorts them and
    cuts each line at the terminal's width)."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return list(self.commands)

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        rows = [(name, cmd.short_help or cmd.get_short_help_str(200)) for name, cmd in self.commands.items()]
        if rows:
            with formatter.section("Commands"):
                formatter.write_dl(rows)

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        if not standalone_mode:  # a caller that handles exceptions itself gets click's behaviour
            return super().main(args, prog_name, complete_var, standalone_mode, **extra)
        try:
            result = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except click.UsageError as exc:
            where = f" (see '{exc.ctx.command_path} --help')" if exc.ctx is not None else ""
            click.echo(f"error: {exc.format_message()}{where}", err=True)
            sys.exit(2)
        except click.ClickException as exc:
            exc.show()
            sys.exit(exc.exit_code)
        except click.exceptions.Abort as exc:
            if isinstance(exc.__cause__, KeyboardInterrupt):  # Ctrl-C: click wraps it in Abort
                click.echo("error: interrupted", err=True)
                sys.exit(130)
            click.echo("Aborted!", err=True)
            sys.exit(1)
        sys.exit(result if isinstance(result, int) else 0)
