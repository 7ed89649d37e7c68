"""The one exception type that the CLI turns into a one-line message and exit code 2."""


class InputError(ValueError):
    """Bad user input; the message names the file or field and what was expected."""


class DeviceError(InputError):
    """A device answered with something that does not parse, or not at all: the execution loop
    stops every device and the CLI reports it in one line (exit code 2), like bad input."""


class CorruptEntry(InputError):
    """A dataset entry whose values are not finite: training stops on it (the stream skips
    entries that are merely unusable, such as too few points near the query)."""
