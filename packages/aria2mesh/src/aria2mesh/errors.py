"""The one exception type that the CLI turns into a one-line message and exit code 2."""


class InputError(ValueError):
    """Bad user input; the message names the file or field and what was expected."""


def one_line(exc: Exception) -> str:
    """An exception's message on one line (MuJoCo's run over several: the error, the element,
    the line number)."""
    return " ".join(line.strip() for line in str(exc).splitlines() if line.strip()) or type(exc).__name__
