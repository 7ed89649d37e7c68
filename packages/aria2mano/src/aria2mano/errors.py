"""The one exception type that the CLI turns into a one-line message and exit code 2."""


class InputError(ValueError):
    """Bad user input; the message names the file or field and what was expected.

    ``param``: the library parameter the message is about, when it is one. The message then
    starts with that name, and a command's error boundary (``cli_errors``) puts the command's
    flag for the parameter in its place, or leaves the name where the command has no such flag.
    """

    def __init__(self, message: str, *, param: str | None = None) -> None:
        if param is not None and not message.startswith(param):
            raise ValueError(f"InputError about {param!r} must start with its name: {message!r}")
        super().__init__(message)
        self.param = param
