"""The subcommands of ``conica``; add a module here and one entry below."""

from . import calibrate, demo, info, synth

COMMANDS = [info, calibrate, synth, demo]
