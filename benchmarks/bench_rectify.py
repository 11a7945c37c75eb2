"""Time the rectification maps and the remap against OpenCV's; measure the
straightness of real boards after undistortion (the paper's Fig. 8 and 9).

    python benchmarks/bench_rectify.py [--repeats 15] [--straightness] [--output FILE] [--build-dir DIR]

Maps: a 1296 x 966 virtual pinhole view (90 deg) from a 1296 x 966 source,
made by ``conica.rectify.rectify_maps`` (C++, one call, all cores; also on
one thread) for the paper's 185-deg EUCM lens (alpha 0.63, beta 1.02) and a
KB4 lens, against ``cv2.fisheye.initUndistortRectifyMap`` (KB4) and
``cv2.omnidir.initUndistortRectifyMap`` (Mei's UCM with distortion, the
``ucmd`` model) for the same view. Remap: ``rectify_image`` with given maps
against ``cv2.remap`` on the same float maps, a 3-channel 8-bit image.
Times are medians over ``--repeats`` runs, wall clock and process CPU time;
the issue's target is maps well under 50 ms.

``--straightness`` (about ten seconds; needs ../shared/data or CONICA_DATA)
undistorts every left image of opencv_fisheye_stereo_jy with OpenCV's
published KB4 calibration of that camera, into a central 1280 x 800 pinhole
view and a 640 x 640 view turned toward the board (both with the source's
focal length, 558 px), detects the 8 x 6 board with
cv2.findChessboardCornersSB and reports, per image, the largest over rows
and columns of the RMS distance of the corners to their best-fit line.

``--output`` writes the Markdown body for benchmarks/run_all.py (which passes
``--build-dir``; this script needs no build of its own). Exits non-zero if
the EUCM maps miss the target.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time
from pathlib import Path
from typing import Callable, List, Tuple

import cv2
import numpy as np

import conica
from conica.rectify import PinholeView, rectify_image, rectify_maps

SIZE = (1296, 966)
TARGET_MS = 50.0  # issue 5

EUCM = conica.EUCM(fu=330.0, fv=330.0, u0=647.5, v0=482.5, alpha=0.63, beta=1.02, size=SIZE)
KB4 = conica.KannalaBrandt4(fu=380.0, fv=380.0, u0=647.5, v0=482.5, k1=-0.0014613, k2=-0.0032986, k3=0.0060576,
                            k4=-0.0037421, size=SIZE)
UCMD = conica.UCMD(fu=700.0, fv=700.0, u0=647.5, v0=482.5, xi=1.2, k1=-0.2, k2=0.05, k3=0.0, k4=5e-4, k5=-3e-4,
                   size=SIZE)
VIEW = PinholeView(size=SIZE, fov_deg=90)


def median_ms(fn: Callable[[], object], repeats: int) -> Tuple[float, float]:
    """Median wall-clock and process CPU milliseconds (CPU time sums the
    threads; on a loaded machine it is the steadier of the two)."""
    fn()  # warm up
    wall, cpu = [], []
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return 1e3 * statistics.median(wall), 1e3 * statistics.median(cpu)


def _K(camera):
    fu, fv, u0, v0 = camera.params[:4]
    return np.array([[fu, 0, u0], [0, fv, v0], [0, 0, 1]])


def maps_table(repeats: int) -> List[str]:
    cores = os.cpu_count() or 1
    rows = [
        ("conica `rectify_maps`, EUCM", lambda: rectify_maps(EUCM, VIEW), f"{cores} threads"),
        ("conica `rectify_maps`, EUCM", lambda: rectify_maps(EUCM, VIEW, num_threads=1), "1 thread"),
        ("conica `rectify_maps`, KB4", lambda: rectify_maps(KB4, VIEW), f"{cores} threads"),
        ("conica `rectify_maps`, KB4", lambda: rectify_maps(KB4, VIEW, num_threads=1), "1 thread"),
        ("conica `rectify_maps`, UCM-D", lambda: rectify_maps(UCMD, VIEW), f"{cores} threads"),
        ("`cv2.fisheye.initUndistortRectifyMap`, KB4",
         lambda: cv2.fisheye.initUndistortRectifyMap(_K(KB4), KB4.params[4:], np.eye(3), VIEW.K, SIZE, cv2.CV_32FC1),
         "OpenCV's threads"),
        ("`cv2.omnidir.initUndistortRectifyMap`, UCM-D",
         lambda: cv2.omnidir.initUndistortRectifyMap(_K(UCMD), UCMD.params[5:9].reshape(1, 4), UCMD.params[4:5],
                                                     np.eye(3), VIEW.K, SIZE, cv2.CV_32FC1,
                                                     cv2.omnidir.RECTIFY_PERSPECTIVE), "OpenCV's threads"),
    ]
    lines = ["| maps, 1296 x 966 pinhole view | threads | median ms | CPU ms |", "|---|---|---:|---:|"]
    for name, fn, threads in rows:
        wall, cpu = median_ms(fn, repeats)
        lines.append(f"| {name} | {threads} | {wall:.1f} | {cpu:.1f} |")
    return lines


def remap_table(repeats: int) -> List[str]:
    rng = np.random.default_rng(1)
    image = rng.integers(0, 255, (SIZE[1], SIZE[0], 3), dtype=np.uint8)
    map_x, map_y, _ = rectify_maps(EUCM, VIEW)
    fixed = cv2.convertMaps(map_x, map_y, cv2.CV_16SC2)
    rows = [
        ("conica `rectify_image`, float maps", lambda: rectify_image(image, EUCM, VIEW, maps=(map_x, map_y))),
        ("`cv2.remap`, the same float maps",
         lambda: cv2.remap(image, map_x, map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)),
        ("`cv2.remap`, the maps converted to fixed point (`cv2.convertMaps`)",
         lambda: cv2.remap(image, fixed[0], fixed[1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)),
    ]
    lines = ["| remap, 1296 x 966 x 3 (8-bit), bilinear | median ms | CPU ms |", "|---|---:|---:|"]
    for name, fn in rows:
        wall, cpu = median_ms(fn, repeats)
        lines.append(f"| {name} | {wall:.2f} | {cpu:.2f} |")
    return lines


def _row_and_column_rms(corners, cols=8, rows=6):
    grid = corners.reshape(rows, cols, 2)
    out = []
    for line in list(grid) + list(grid.transpose(1, 0, 2)):
        centred = line - line.mean(0)
        out.append(math.sqrt(np.mean((centred @ np.linalg.svd(centred)[2][1]) ** 2)))
    return max(out)


def straightness_table() -> List[str]:
    root = Path(os.environ["CONICA_DATA"]) if "CONICA_DATA" in os.environ else \
        Path(__file__).resolve().parents[1].parent / "shared" / "data"
    left = root / "opencv_fisheye_stereo_jy" / "left"
    if not left.is_dir():
        return [f"(no data at {left})"]
    camera = conica.KannalaBrandt4(fu=558.478, fv=560.507, u0=620.459, v0=381.939, k1=-0.0014613, k2=-0.0032986,
                                   k3=0.0060576, k4=-0.0037421, size=(1280, 800))
    central = PinholeView(size=(1280, 800), focal=558.0)
    central_maps = rectify_maps(camera, central)[:2]
    flags = cv2.CALIB_CB_NORMALIZE_IMAGE
    lines = ["| image | board centre, deg from axis | worst line, distorted image px | worst line, central view px "
             "| worst line, rotated view px |", "|---|---:|---:|---:|---:|"]
    worst = {"central": [], "rotated": []}
    for path in sorted(left.glob("*.jpg")):
        image = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
        ok, raw = cv2.findChessboardCorners(image, (8, 6))
        if not ok:
            lines.append(f"| {path.stem} | board not found in the distorted image | | | |")
            continue
        raw = cv2.cornerSubPix(image, raw, (5, 5), (-1, -1),
                               (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-3)).reshape(-1, 2)
        ray, _ = camera.unproject(raw.mean(0).astype(np.float64))
        yaw = math.degrees(math.atan2(ray[0], ray[2]))
        pitch = math.degrees(math.atan2(-ray[1], math.hypot(ray[0], ray[2])))
        rotated = PinholeView(size=(640, 640), focal=558.0, yaw_deg=yaw, pitch_deg=pitch)
        cells = []
        for name, out in (("central", rectify_image(image, camera, central, maps=central_maps)),
                          ("rotated", rectify_image(image, camera, rotated))):
            found, corners = cv2.findChessboardCornersSB(out, (8, 6), flags=flags)
            if found:
                value = _row_and_column_rms(corners.reshape(-1, 2).astype(np.float64))
                worst[name].append(value)
                cells.append(f"{value:.3f}")
            else:
                cells.append("not found")
        lines.append(f"| {path.stem} | {math.degrees(math.acos(ray[2])):.0f} | "
                     f"{_row_and_column_rms(raw.astype(np.float64)):.2f} | {cells[0]} | {cells[1]} |")
    for name, values in worst.items():
        if values:
            lines.append(f"\n{name} view: board found in {len(values)} images; worst line median "
                         f"{statistics.median(values):.3f} px, max {max(values):.3f} px; "
                         f"{sum(v < 0.3 for v in values)} of {len(values)} under 0.3 px.")
    return lines


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--straightness", action="store_true", help="also measure real boards (about ten seconds)")
    parser.add_argument("--output", type=Path, help="write the Markdown body here instead of stdout")
    parser.add_argument("--build-dir", help="unused: this benchmark needs only the installed package")
    args = parser.parse_args(argv)

    eucm_ms = median_ms(lambda: rectify_maps(EUCM, VIEW), args.repeats)[0]
    body = maps_table(args.repeats) + [""] + remap_table(args.repeats)
    if args.straightness:
        body += ["", "Straightness of real boards after undistortion (opencv_fisheye_stereo_jy, left):", ""]
        body += straightness_table()
    body += ["", f"EUCM maps: {eucm_ms:.1f} ms against the target of < {TARGET_MS:.0f} ms."]
    text = "\n".join(body) + "\n"
    if args.output:
        args.output.write_text(text)
    else:
        sys.stdout.write(text)
    return 0 if eucm_ms < TARGET_MS else 1


if __name__ == "__main__":
    sys.exit(main())
