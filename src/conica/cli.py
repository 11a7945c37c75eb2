"""The ``conica`` command. Each subcommand is a thin wrapper of one public
function, defined in its own module under ``conica.commands`` with a
``register(subparsers)`` that adds its parser; ``conica SUBCOMMAND --help``
is its manual."""

from __future__ import annotations

import argparse
import os
import signal
import sys
from typing import List, Optional

from .commands import COMMANDS
from .errors import ConicaError, OutputExistsError


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="conica", description="Camera models and calibration for fisheye, wide-angle and catadioptric cameras.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in COMMANDS:
        command.register(sub)
    return parser


def main(argv: Optional[List[str]] = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.run(args) or 0)
    except OutputExistsError as e:
        print(f"conica {args.command}: error: {e}; --force replaces it", file=sys.stderr)
        return 2
    except ConicaError as e:
        print(f"conica {args.command}: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # Ctrl-C: what was finished is kept (e.g. cached detections)
        print(f"conica {args.command}: interrupted", file=sys.stderr)
        return 128 + signal.SIGINT
    except BrokenPipeError:  # output piped into `head` and the like
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
