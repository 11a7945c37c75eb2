"""The subcommands of ``conica``; add a module here and one entry below."""

from . import demo, info, synth

COMMANDS = [info, synth, demo]
