"""The ``conica`` command. Each subcommand is a thin wrapper of one public
function; ``conica SUBCOMMAND --help`` is its manual."""

from __future__ import annotations

import argparse
import sys
from typing import List, Optional

from .camera_file import CameraFileError, load
from .info import describe


def _cmd_info(args: argparse.Namespace) -> int:
    print(describe(load(args.camera)))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="conica", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    info = sub.add_parser("info", help="describe a camera file: model, parameters, field of view",
                          description="Print the model, its parameters, its field of view (the largest "
                                      "valid ray angle and the angles at the image border and corners) "
                                      "and, for EUCM, the conic type and the unprojection radius.")
    info.add_argument("camera", help="a YAML camera file")
    info.set_defaults(run=_cmd_info)
    return parser


def main(argv: Optional[List[str]] = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except CameraFileError as e:
        print(f"conica {args.command}: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
