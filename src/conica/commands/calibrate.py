"""``conica calibrate IMAGES_OR_DIRS... --cols C --rows R --square S --model M|auto --out DIR``, and
``conica calibrate --rig NAME=DIR NAME=DIR... --cols C --rows R --square S --model M|NAME=M,... --out DIR``."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..calib.calibrate import AUTO, calibrate
from ..calib.compare import DEFAULT_FOLDS, comparison_table
from ..calib.cross_validation import AUTOMATIC, AUTOMATIC_MIN_FRAMES, HALVES, cross_validation_table
from ..calib.output import frame_table, summary, written_files
from ..calib.rig_calibrate import calibrate_rig
from ..calib.rig_output import rig_summary
from ..errors import InputError, TargetError
from ..models import MODELS
from ..target_file import read_target
from ..targets import Checkerboard


def _board(args: argparse.Namespace):
    given = [args.cols, args.rows, args.square]
    if args.target is not None:
        if any(v is not None for v in given):
            raise InputError("give the board either by --target or by --cols, --rows and --square, not both")
        return read_target(args.target)
    if all(v is None for v in given):
        return None
    if any(v is None for v in given):
        raise InputError("a checkerboard needs all of --cols, --rows and --square")
    try:
        return Checkerboard(args.cols, args.rows, args.square)
    except ValueError as e:
        raise TargetError(str(e)) from None


def _names(text: str, what: str) -> list:
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise InputError(f"{what}: expected a comma-separated list, got {text!r}")
    return names


def _fixed(args: argparse.Namespace):
    """--fix: None (each model's default), [] for 'none', or the names given."""
    return None if args.fix is None else ([] if args.fix == "none" else _names(args.fix, "--fix"))


def _rig_inputs(pairs: list) -> dict:
    inputs = {}
    for pair in pairs:
        name, sep, folder = pair.partition("=")
        if not sep or not name or not folder:
            raise InputError(f"--rig: expected NAME=DIR for each camera, got {pair!r}")
        if name in inputs:
            raise InputError(f"--rig: camera {name} is given twice")
        inputs[name] = [folder]
    if len(inputs) < 2:
        raise InputError("--rig needs at least two cameras (NAME=DIR NAME=DIR ...)")
    return inputs


def _rig_models(text: str, cameras: list):
    if "=" not in text:
        return text
    models = {}
    for item in _names(text, "--model"):
        name, sep, model = item.partition("=")
        if not sep or name not in cameras:
            raise InputError(f"--model: expected NAME=MODEL for cameras of --rig ({', '.join(cameras)}), got {item!r}")
        models[name] = model
    return models


def run_rig(args: argparse.Namespace) -> int:
    if args.inputs:
        raise InputError("with --rig, give each camera's images as NAME=DIR, not as IMAGES_OR_DIRS")
    if args.cross_validate not in (None, AUTOMATIC):
        raise InputError("--cross-validate calibrates one camera; calibrate each camera of the rig by itself to "
                         "cross-validate it")
    board = _board(args)
    if board is None:
        raise InputError("a rig calibration needs the target: --target FILE, or --cols, --rows and --square")
    inputs = _rig_inputs(args.rig)
    fixed = _fixed(args)
    result = calibrate_rig(inputs, board, model=_rig_models(args.model, list(inputs)), out=args.out,
                           force=args.force, fixed=fixed, tolerance=args.sync_tolerance, frame_list=args.frames,
                           jobs=args.jobs,
                           quiet=args.quiet, use_cache=not args.no_cache)
    print(rig_summary(result))
    names = ", ".join(f"camera_{n}.yaml" for n in result.rig.names)
    print(f"wrote {args.out}/: rig.yaml, {names}, residuals.csv, frames.csv, report.html")
    return 0


def run(args: argparse.Namespace) -> int:
    if args.rig:
        return run_rig(args)
    if not args.inputs:
        raise InputError("give the images, folders or corner files to calibrate (or --rig NAME=DIR ...)")
    compare = _names(args.compare, "--compare") if args.compare else []
    fixed = _fixed(args)
    result = calibrate(args.inputs, _board(args), model=args.model, out=args.out, force=args.force,
                       compare=compare, folds=args.folds, fixed=fixed, dsc=args.dsc, jobs=args.jobs,
                       quiet=args.quiet, use_cache=not args.no_cache, refine=args.refine,
                       bow=not args.flat_board, cross_validate=args.cross_validate)
    out = Path(args.out)
    for row in result.passes:
        print(f"pass {row['pass']}: {row['corners']} corners" + (f" ({row['added']} added with the camera model)"
                                                                 if "added" in row else ""))
    print(frame_table(result))
    print()
    print(summary(result))
    if result.comparison is not None:
        print()
        print(comparison_table(result.comparison))
    if result.choice is not None:
        print(f"model chosen: {result.choice['why']}")
    if result.cross_validation is not None:
        print()
        print(cross_validation_table(result.cross_validation))
    print(f"wrote {out}/: {', '.join(written_files(result))}")
    print(f"report: {out / 'report.html'}")
    return 0


def register(sub) -> None:
    p = sub.add_parser(
        "calibrate", help="calibrate a camera from images of a target (checkerboard, AprilGrid, ChArUco) or corners",
        description="Detect the checkerboard's inner corners in every image (in parallel, cached by image "
                    "content), find an initial camera with no guess from you, solve the intrinsics and all "
                    "board poses jointly with outlier rejection, and write DIR/camera.yaml (with the "
                    "standard deviations and a calibration block), DIR/residuals.csv, DIR/corners.json, "
                    "DIR/poses.csv and DIR/report.html (and DIR/comparison.json with --compare) as one "
                    "transaction: DIR is written whole or "
                    "not at all, so it may hold nothing but an earlier calibration. "
                    "Instead of images, give corner files: conica's .json (see docs/calibration.md) or "
                    "BabelCalib's .orpc (with the target's .dsc beside them or named by --dsc).")
    p.add_argument("inputs", nargs="*", metavar="IMAGES_OR_DIRS",
                   help="images (PNG, JPEG, PGM, BMP, TIFF; 8 or 16 bit), folders of them, or corner files")
    p.add_argument("--board", choices=["checkerboard"], default="checkerboard",
                   help="the target (default: %(default)s)")
    p.add_argument("--target", metavar="FILE",
                   help="the target: Kalibr's target YAML (aprilgrid, checkerboard), conica's YAML (charuco, "
                        "aprilgrid, checkerboard, multiboard) or BabelCalib's .dsc (with its .tp); see docs/targets.md")
    p.add_argument("--cols", type=int, help="inner corners per row (OpenCV's patternSize width)")
    p.add_argument("--rows", type=int, help="inner corners per column")
    p.add_argument("--square", type=float, help="side of a square, metres")
    p.add_argument("--model", default="eucm",
                   help=f"camera model: {', '.join(MODELS)}, or {AUTO}: the model with the lowest cross-validated "
                        "RMS of those of --compare (default: every closed-form model, all but eucm_spline), chosen "
                        "after comparing them on the same corners "
                        "(default: %(default)s)")
    p.add_argument("--out", required=True, metavar="DIR", help="folder for the results (created if needed)")
    p.add_argument("--force", action="store_true", help="replace DIR when it holds an earlier calibration")
    p.add_argument("--compare", metavar="M1,M2,...",
                   help="also fit these models on the same corners (the EUCM fit's inliers) and write "
                        "DIR/comparison.json (sigma, RMS, solve time and a cross-validated RMS over every held-out "
                        "corner per model)")
    p.add_argument("--folds", type=int, default=DEFAULT_FOLDS, help="cross-validation folds for --compare and "
                                                                     "--model auto (default: %(default)s)")
    p.add_argument("--cross-validate", nargs="?", const=HALVES, default=AUTOMATIC, metavar="halves|GROUPS",
                   help="after the calibration, calibrate parts of the frames each by itself (every model of "
                        "--compare, else the calibrated one) and write DIR/cross_validation.json: the projection "
                        "difference at infinity between the parts after the best rotation, over the region their "
                        "corners cover and the whole image, against their combined uncertainty. 'halves' (the "
                        "default): the used frames' first and second half in file order; GROUPS: a file of one "
                        "group a line (image names or globs), every pair of groups compared. Give it after the "
                        "images, or as --cross-validate=halves. Without it, the halves are cross-validated for "
                        f"the calibrated model alone when it has a closed form and at least {AUTOMATIC_MIN_FRAMES} "
                        "frames are used, so that the report can say whether the uncertainty describes the error")
    p.add_argument("--no-cross-validate", dest="cross_validate", action="store_const", const=None,
                   help="no cross-validation, not even the automatic one")
    p.add_argument("--fix", metavar="P1,P2,...|none",
                   help="parameters to hold at their initial value (default: the pinhole's k4,k5,k6; "
                        "'none' frees all)")
    p.add_argument("--rig", nargs="+", metavar="NAME=DIR",
                   help="calibrate a rig: each camera's images, the first camera being the rig frame; frames are "
                        "matched by file name (the same name, names differing by the camera's word such as "
                        "left/right, or timestamps), and DIR gets rig.yaml, camera_NAME.yaml per camera, "
                        "residuals.csv, frames.csv and report.html. --model may then be NAME=MODEL,NAME=MODEL")
    p.add_argument("--sync-tolerance", type=float, metavar="T",
                   help="with --rig and timestamped names: the largest difference between matched timestamps, "
                        "in their units (default: a quarter of the first camera's median interval)")
    p.add_argument("--frames", metavar="LIST",
                   help="with --rig: a file of one line per frame naming each camera's image in --rig's order "
                        "(spaces or commas between them, - where a camera has none), instead of matching by name")
    p.add_argument("--dsc", help="BabelCalib target file for .orpc corner files")
    refine = p.add_mutually_exclusive_group()
    refine.add_argument("--refine", action="store_true", default=None,
                        help="after a first calibration, find the corners it predicts that the detector missed "
                             "(near the rim of a fisheye), refine them in a window sized to the local tag or square, "
                             "and calibrate again; prints the corners per pass (default for AprilGrid and ChArUco "
                             "targets)")
    refine.add_argument("--no-refine", dest="refine", action="store_false",
                        help="calibrate from the detector's corners alone, also for AprilGrid and ChArUco targets")
    p.add_argument("--flat-board", action="store_true",
                   help="take the board as flat; by default the board's out-of-plane bow (mrcal's two "
                        "parabolic terms; each board's, for a multi-board target) is solved with the camera "
                        "where the views determine it")
    p.add_argument("--jobs", type=int, help="detection threads (default: every core)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--no-cache", action="store_true", help="neither read nor write the detection cache "
                                                            "($CONICA_CACHE_DIR or ~/.cache/conica)")
    p.set_defaults(run=run)
