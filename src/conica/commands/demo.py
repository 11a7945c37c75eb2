"""``conica demo``: render a fisheye dataset, calibrate it, compare with the truth."""

from __future__ import annotations

import argparse

from ..demo import DEMO_LENS, run_demo
from ..errors import InputError
from .synth import stderr_progress


def run(args: argparse.Namespace) -> int:
    try:
        run_demo(args.out, frames=args.frames, seed=args.seed, progress=stderr_progress("demo"))
    except (ValueError, RuntimeError, OSError) as e:
        raise InputError(str(e)) from None
    return 0


def register(sub) -> None:
    p = sub.add_parser(
        "demo", help="render a synthetic fisheye dataset, calibrate it and compare with the truth",
        description=f"Render images of a checkerboard through the {DEMO_LENS} preset (a 185 deg EUCM fisheye "
                    "like the paper's FE185C057HA-1) into OUT/images, calibrate them into OUT/calibration, "
                    "and print each parameter's true value, estimate, error, reported standard deviation "
                    "and error/stddev, the RMS residual, and the projection error against the true lens "
                    "over the covered field of view. OUT is replaced only if it is empty or a previous "
                    "demo's folder.")
    p.add_argument("--out", default="conica-demo", help="the demo folder (default %(default)s)")
    p.add_argument("--frames", type=int, default=30, help="number of images (default %(default)s)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default %(default)s)")
    p.set_defaults(run=run)
