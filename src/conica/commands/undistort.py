"""``conica undistort CAMERA.yaml IMAGES... --out DIR``."""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from ..camera_file import load
from ..errors import InputError, OutputExistsError
from ..rectify import DEFAULT_FOV_DEG, VIRTUAL_CAMERA_FILE, make_view, undistort_files


def _size(text: str):
    match = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text)
    if not match or int(match.group(1)) <= 0 or int(match.group(2)) <= 0:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT, e.g. 1280x800, got '{text}'")
    return int(match.group(1)), int(match.group(2))


def run(args: argparse.Namespace) -> int:
    camera = load(args.camera)
    size = args.size or camera.size
    try:
        view = make_view(args.to, size, fov_deg=args.fov, focal=args.focal, yaw_deg=args.yaw,
                         pitch_deg=args.pitch, roll_deg=args.roll)
        result = undistort_files(camera, args.images, view, args.out, force=args.force,
                                 camera_path=args.camera)
    except ValueError as e:
        raise InputError(str(e)) from None
    except OutputExistsError as e:
        raise OutputExistsError(f"{e}; use --force to overwrite") from None
    for path, reason in result.skipped:
        print(f"conica undistort: skipping {path}: {reason}", file=sys.stderr)
    if not result.written:
        raise InputError(f"none of the {len(args.images)} images could be undistorted")
    print(f"{view!r}")
    print(f"wrote {len(result.written)} of {len(args.images)} images to {args.out}")
    if args.to == "pinhole":
        print(f"wrote the virtual pinhole camera to {Path(args.out) / VIRTUAL_CAMERA_FILE}")
    return 0


def register(sub) -> None:
    defaults = ", ".join(f"{k} {v:g}" for k, v in DEFAULT_FOV_DEG.items())
    p = sub.add_parser(
        "undistort", help="re-render images as a virtual pinhole, cylindrical or equirectangular camera",
        description="Undistort images of a calibrated camera into a virtual camera (the paper's Fig. 8 and 9), "
                    "optionally rotated toward a region at the border. Pixels with no source are black. "
                    "Writes DIR/NAME.png for each input NAME.* and, for --to pinhole, DIR/camera.yaml (the "
                    "virtual pinhole camera, with the view's rotation from the source camera). Refuses to "
                    "overwrite without --force, and always refuses to write over an input (the camera file "
                    "or an image); skips (and names) images it cannot read, and exits non-zero if none could "
                    "be done.")
    p.add_argument("camera", help="a YAML camera file")
    p.add_argument("images", nargs="+", help="images taken by that camera")
    p.add_argument("--to", choices=("pinhole", "cylindrical", "equirect"), default="pinhole",
                   help="the virtual camera (default pinhole)")
    lens = p.add_mutually_exclusive_group()
    lens.add_argument("--fov", type=float, metavar="DEG",
                      help=f"horizontal field of view in degrees (default: {defaults})")
    lens.add_argument("--focal", type=float, metavar="PX",
                      help="focal length in pixels (per radian for cylindrical and equirect) instead of --fov")
    p.add_argument("--yaw", type=float, default=0.0, metavar="DEG", help="turn the view right (degrees)")
    p.add_argument("--pitch", type=float, default=0.0, metavar="DEG", help="turn the view up (degrees)")
    p.add_argument("--roll", type=float, default=0.0, metavar="DEG",
                   help="roll the view about its axis (degrees; the scene turns counter-clockwise)")
    p.add_argument("--size", type=_size, metavar="WxH", help="output size (default: the camera's image size)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created if missing)")
    p.add_argument("--force", action="store_true", help="overwrite existing outputs")
    p.set_defaults(run=run)
