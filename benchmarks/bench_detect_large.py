"""Checkerboard detection on a large (40-48 MP) image: time, peak memory, accuracy.

    python benchmarks/bench_detect_large.py [--scale 4] [--image FILE] [--keep FILE]

A 9 x 6 board is rendered through a pinhole camera at 2000 x 1500 with
conica.synth (3 x 3 supersampling, blur, noise), then upscaled ``--scale``
times with bicubic interpolation (4: 8000 x 6000, 48 MP) and blurred by
``--blur`` px per unit of scale (default 2: 8 px at 48 MP, the optics of a
phone's 48 MP sensor; at this blur OpenCV's classic detector no longer finds
the board at full resolution, and a quarter-size copy does).
The true corners scale with the image: ``(x + 0.5) * scale - 0.5``
(pixel centres at integer coordinates). The detection runs in a child
process (its VmHWM is its own peak resident memory, image included);
reported: whether the board was found, the seconds, the peak memory (GiB)
and the mean and largest distance of the detected corners from the truth.
``--image`` detects in an existing image instead (no truth); ``--keep``
saves the rendered image.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import cv2
import numpy as np

import conica
from conica import Checkerboard
from conica.synth import render_board

BOARD = Checkerboard(9, 6, 0.04)
SMALL_SIZE = (2000, 1500)

CHILD = """
import json, sys, time
import cv2
from conica import Checkerboard
from conica.calib.detect import detect_checkerboard
gray = cv2.imread(sys.argv[1], cv2.IMREAD_GRAYSCALE)
start = time.perf_counter()
det = detect_checkerboard(gray, Checkerboard(9, 6, 0.04))
seconds = time.perf_counter() - start
with open("/proc/self/status") as f:  # VmHWM: this process's own peak (ru_maxrss survives exec)
    peak_kib = next(int(line.split()[1]) for line in f if line.startswith("VmHWM:"))
print(json.dumps({"found": det is not None, "seconds": seconds, "peak_gib": peak_kib / 2 ** 20,
                  "corners": None if det is None else det.corners_px.tolist()}))
"""


def large_image(scale: int, blur: float):
    """``(image, true corners)``: the board rendered small, upscaled ``scale`` times."""
    w, h = SMALL_SIZE
    camera = conica.Pinhole(fu=1700.0, fv=1700.0, u0=(w - 1) / 2, v0=(h - 1) / 2, k1=0, k2=0, p1=0, p2=0, k3=0,
                            k4=0, k5=0, k6=0, size=SMALL_SIZE)
    angle = np.radians(20.0)
    R = cv2.Rodrigues(np.array([angle, 0.3 * angle, 0.0]))[0]
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = np.array([0.0, 0.0, 0.75]) - R @ BOARD.points.mean(axis=0)
    small = render_board(camera, BOARD, T, supersample=3, rng=1)
    truth, _ = camera.project(BOARD.points @ R.T + T[:3, 3])
    big = cv2.resize(small, (w * scale, h * scale), interpolation=cv2.INTER_CUBIC)
    big = cv2.GaussianBlur(big, (0, 0), blur * scale)
    return big, (truth + 0.5) * scale - 0.5


def measure(path: Path) -> dict:
    out = subprocess.run([sys.executable, "-c", CHILD, str(path)], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scale", type=int, default=4, help="upscaling of the 2000 x 1500 rendering (default 4)")
    parser.add_argument("--blur", type=float, default=2.0, help="blur sigma per unit of scale, px (default 2)")
    parser.add_argument("--image", type=Path, help="detect in this image instead (no truth)")
    parser.add_argument("--keep", type=Path, help="save the rendered image here")
    args = parser.parse_args()
    truth = None
    with tempfile.TemporaryDirectory() as tmp:
        path = args.image
        if path is None:
            image, truth = large_image(args.scale, args.blur)
            path = args.keep or Path(tmp) / "large.png"
            cv2.imwrite(str(path), image)
        shape = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE).shape
        result = measure(path)
    line = (f"{shape[1]}x{shape[0]} ({shape[0] * shape[1] / 1e6:.0f} MP): found={result['found']}  "
            f"{result['seconds']:.2f} s  peak {result['peak_gib']:.2f} GiB")
    if result["found"] and truth is not None:
        err = np.linalg.norm(np.array(result["corners"]) - truth, axis=1)
        line += f"  corner error mean {err.mean():.3f} px, max {err.max():.3f} px"
    print(line)


if __name__ == "__main__":
    main()
