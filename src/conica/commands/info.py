"""``conica info CAMERA.yaml``."""

from __future__ import annotations

import argparse

from ..camera_file import load
from ..info import describe


def run(args: argparse.Namespace) -> int:
    print(describe(load(args.camera)))
    return 0


def register(sub) -> None:
    p = sub.add_parser(
        "info", help="describe a camera file: model, parameters, field of view",
        description="Print the model, its parameters, its field of view (the largest valid ray angle and "
                    "the angles at the image border and corners) and, for EUCM, the conic type of the "
                    "projection surface and the largest radius that unprojects (eq. 39).")
    p.add_argument("camera", help="a YAML camera file")
    p.set_defaults(run=run)
