"""Errors that the ``conica`` command reports as one line and exit code 2."""


class CommandError(Exception):
    """A user-facing failure of a command (bad input, nothing usable, a solve
    that did not converge). The message says what and where."""
