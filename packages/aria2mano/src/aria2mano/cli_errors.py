"""The one error boundary of the package's commands: an anticipated failure (``InputError``) is printed
as one line, ``error: <file or field>: <what was expected>``, with exit code 2."""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

import click

from aria2mano.errors import InputError


class CliError(click.ClickException):
    """Printed as one line, ``error: <file or field>: <what was expected>``, exit code 2."""

    exit_code = 2

    def show(self, file=None) -> None:
        click.echo(f"error: {self.format_message()}", err=True, file=file)


def reports_input_errors(fn: Callable[..., Any]) -> Callable[..., Any]:
    """Decorate a command: its ``InputError`` becomes a one-line ``CliError``."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return fn(*args, **kwargs)
        except InputError as exc:
            raise CliError(str(exc)) from None

    return wrapper
