"""The subcommands of ``conica``; add a module here and one entry below."""

from . import info

COMMANDS = [info]
