"""``conica synth --lens LENS --out DIR``: synthetic board images with ground truth; ``--rig PRESET|RIG.yaml``
renders a rig instead."""

from __future__ import annotations

import argparse
import math
import sys

from ..errors import InputError
from ..rig import load_rig
from ..synth import DEFAULT_BOARD, PRESETS, render_dataset
from ..synth.lens import Lens
from ..synth.rig import RIG_PRESETS, render_rig, rig_preset
from ..target_file import read_target
from ..targets import Checkerboard


def stderr_progress(command: str):
    """A progress callback that reports ``done/total`` images on stderr, on
    one line rewritten in place where stderr is a terminal."""
    live = sys.stderr.isatty()

    def report(done: int, total: int) -> None:
        text = f"conica {command}: rendered {done}/{total} images"
        if live:
            print("\r" + text, end="\n" if done == total else "", file=sys.stderr, flush=True)
        else:
            print(text, file=sys.stderr, flush=True)
    return report


def _rig(spec: str):
    """(lenses, T_cam_rig) of a rig preset or a rig file."""
    if spec in RIG_PRESETS:
        return rig_preset(spec)
    rig = load_rig(spec)
    return {n: Lens(f"{spec}:{n}", c) for n, c in zip(rig.names, rig.cameras)}, list(rig.T_cam_rig)


def run_rig(args: argparse.Namespace) -> int:
    lenses, T_cam_rig = _rig(args.rig)
    try:
        board = Checkerboard(args.cols, args.rows, args.square)
        rig = render_rig(lenses, T_cam_rig, args.out, frames=args.frames, board=board, seed=args.seed,
                         force=args.force, supersample=args.supersample)
    except (ValueError, RuntimeError, OSError) as e:
        raise InputError(str(e)) from None
    print(f"wrote a rig of {len(rig.names)} cameras ({', '.join(rig.names)}) to {args.out}: rig.yaml and, per "
          "camera, its images and truth.json")
    return 0


def _bow(text):
    """``--bow BX,BY``: two finite numbers (metres), or None."""
    if text is None:
        return None
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if len(values) != 2 or not all(map(math.isfinite, values)):
        raise InputError(f"--bow {text}: expected two numbers in metres, BX,BY (e.g. 0.0005,0)")
    return values


def run(args: argparse.Namespace) -> int:
    if args.rig:
        return run_rig(args)
    if not args.lens:
        raise InputError("give --lens (or --rig)")
    board = read_target(args.target) if args.target is not None else None
    try:
        board = board or Checkerboard(args.cols, args.rows, args.square)
        truth = render_dataset(args.lens, args.out, frames=args.frames, board=board, seed=args.seed,
                               force=args.force, supersample=args.supersample, partial=args.partial,
                               bow=_bow(args.bow), progress=stderr_progress("synth"))
    except (ValueError, RuntimeError, OSError) as e:
        raise InputError(str(e)) from None
    print(f"wrote {len(truth.frames)} images and truth.json to {args.out} "
          f"({truth.camera.model}, {truth.camera.size[0]} x {truth.camera.size[1]})")
    return 0


def register(sub) -> None:
    p = sub.add_parser(
        "synth", help="render synthetic board images with their ground truth",
        description="Render checkerboard (or, with --target, AprilGrid and ChArUco) images through a lens "
                    "(a preset or a YAML camera file) with poses that cover its field of view, and write "
                    "DIR/img_000.png ... and DIR/truth.json: "
                    "the true camera, the board, and per image its pose T_cam_board and the true pixel "
                    "of every corner in board-id order (docs/synthetic.md). The same --seed gives the "
                    "same images.")
    p.add_argument("--lens", help=f"a preset ({', '.join(PRESETS)}) or a YAML camera file")
    p.add_argument("--rig", help=f"render a rig instead: a preset ({', '.join(RIG_PRESETS)}) or a rig file; writes "
                                 "DIR/rig.yaml (the truth) and DIR/NAME/ per camera, the frames named alike")
    p.add_argument("--board", choices=["checkerboard"], default="checkerboard", help="the target type")
    p.add_argument("--target", metavar="FILE",
                   help="render this target instead of --cols/--rows/--square: an AprilGrid, ChArUco or "
                        "checkerboard description (Kalibr's or conica's YAML, docs/targets.md)")
    p.add_argument("--partial", action="store_true",
                   help="for AprilGrid and ChArUco: poses that let parts of the board leave the image or the "
                        "image circle")
    p.add_argument("--bow", metavar="BX,BY",
                   help="bend the planar board out of its plane by BX and BY metres (mrcal's two parabolic "
                        "terms: the height of the board's middle above its edges along x and y), each board of "
                        "a multi-board --target alike; in truth.json")
    p.add_argument("--cols", type=int, default=DEFAULT_BOARD.cols, help="inner corners per row (default %(default)s)")
    p.add_argument("--rows", type=int, default=DEFAULT_BOARD.rows,
                   help="inner corners per column (default %(default)s)")
    p.add_argument("--square", type=float, default=DEFAULT_BOARD.square,
                   help="square side in metres (default %(default)s)")
    p.add_argument("--frames", type=int, default=30, help="number of images (default %(default)s)")
    p.add_argument("--out", required=True, help="the output folder; must be absent or empty unless --force")
    p.add_argument("--seed", type=int, default=0, help="random seed (default %(default)s)")
    p.add_argument("--supersample", type=int, default=3,
                   help="sub-pixels per pixel along each axis (default %(default)s)")
    p.add_argument("--force", action="store_true", help="replace a non-empty output folder")
    p.set_defaults(run=run)
