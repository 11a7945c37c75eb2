"""Stereo on the 34 jy pairs (issue 12 parts 3 and 4), the tables of docs/results.md.

    python benchmarks/stereo_results.py [--data DIR] [--model ucmd] [--modes sgbm_3way,sgbm]

The rig of opencv_fisheye_stereo_jy is calibrated (``calibrate_rig``,
detection cached) with ``--model``: UCM-D by default, the parametric model
whose contiguous halves of jy agree best (docs/results.md, "Cross-validation
on real data"; the jy lens needs its tangential terms), KB4 as OpenCV's
fisheye has it. On the corners detected by conica in both images of every
pair:

- rectification: |v_left - v_right| of every corner seen in both, in the
  pinhole, equirect and cylindrical views (``row_differences``), over all
  pairs: median, 95th percentile, max;
- triangulation: each pair's corners (``triangulate_optimal``), the mean of
  every side between neighbouring corners against the 24.4 mm square, with
  and without the corners that fail the epipolar check (reprojection error
  of the triangulated point above ``EPIPOLAR_PX`` in either image: a
  detection that no point in space explains);
- dense depth: ``depth_from_pair`` (equirect and pinhole views, 320
  disparities: the nearest board is 0.2 m away) read at each corner of the
  original left image, against the triangulated range: per pair the median
  of |dense - sparse| / sparse, and over all corners.

Prints Markdown.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import cv2
import numpy as np

from conica.calib.calibrate import load_observations
from conica.calib.rig_calibrate import calibrate_rig
from conica.geometry.triangulation import reprojection_errors, triangulate_optimal
from conica.stereo import SgbmSettings, depth_from_pair, rectify_pair, row_differences
from conica.targets import Checkerboard
from conica.transforms import pose_rotation

BOARD = Checkerboard(8, 6, 0.0244)
#: Reprojection error (px) above which a corner pair is a false match: 10 sigma of jy's 0.3 px corners.
EPIPOLAR_PX = 3.0
DEFAULT_DATA = Path(os.environ.get("CONICA_DATA", Path(__file__).resolve().parents[1] / ".." / "shared" / "data"))


def mean_side(ids: np.ndarray, X: np.ndarray) -> float:
    """The mean distance between triangulated neighbours (ids ``ids`` of the
    board, points ``X``) along the board's rows and columns."""
    grid = np.full((BOARD.rows * BOARD.cols, 3), np.nan)
    grid[ids] = X
    grid = grid.reshape(BOARD.rows, BOARD.cols, 3)
    return float(np.nanmean(np.concatenate([np.linalg.norm(np.diff(grid, axis=k), axis=-1).ravel() for k in (0, 1)])))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=DEFAULT_DATA)
    parser.add_argument("--model", default="ucmd", help="the rig's camera model (default ucmd)")
    parser.add_argument("--modes", default="sgbm_3way", help="StereoSGBM modes to measure, comma-separated")
    args = parser.parse_args(argv)
    jy = args.data / "opencv_fisheye_stereo_jy"
    rig = calibrate_rig({"left": [jy / "left"], "right": [jy / "right"]}, BOARD, args.model, quiet=True,
                        log=lambda m: None).rig
    obs = [load_observations([jy / s], BOARD, quiet=True, log=lambda m: None) for s in ("left", "right")]
    right = {os.path.basename(f.name): f for f in obs[1].frames}
    pairs = [(f, right[os.path.basename(f.name)]) for f in obs[0].frames if os.path.basename(f.name) in right]
    t = rig.T_cam_cam("right", "left")
    print(f"{len(pairs)} pairs; {args.model} rig, baseline {rig.baseline('left', 'right'):.5f} m, "
          f"T = ({', '.join(f'{v:.5f}' for v in t[4:])}) m\n")

    print("| views | corners | median px | 95th percentile px | max px |\n|---|---:|---:|---:|---:|")
    for kind in ("pinhole", "equirect", "cylindrical"):
        pair = rectify_pair(rig, kind=kind, maps=False)
        d = []
        for a, b in pairs:
            _, ia, ib = np.intersect1d(a.ids, b.ids, return_indices=True)
            d.append(row_differences(pair, a.corners_px[ia], b.corners_px[ib]))
        d = np.abs(np.concatenate(d))
        print(f"| {kind} | {d.size} | {np.median(d):.3f} | {np.percentile(d, 95):.3f} | {d.max():.2f} |")

    rows, squares, dropped = [], [], []
    for a, b in pairs:
        common, ia, ib = np.intersect1d(a.ids, b.ids, return_indices=True)
        ra, _ = rig.cameras[0].unproject(a.corners_px[ia])
        rb, _ = rig.cameras[1].unproject(b.corners_px[ib])
        tri = triangulate_optimal(ra, rb, pose_rotation(t), t[4:])
        ea, eb = reprojection_errors(rig.cameras[0], a.corners_px[ia], rig.cameras[1], b.corners_px[ib], tri.X_a,
                                     pose_rotation(t), t[4:])
        consistent = np.maximum(ea, eb) <= EPIPOLAR_PX
        squares.append([mean_side(common, tri.X_a), mean_side(common[consistent], tri.X_a[consistent])])
        dropped.extend(f"{os.path.basename(a.name)} corner {i}" for i in common[~consistent])
        rows.append((a, ia, np.linalg.norm(tri.X_a, axis=1)))
    squares = np.array(squares)
    for k, what in enumerate(("every corner", f"corners within {EPIPOLAR_PX:g} px of their triangulated point "
                                               f"(dropped: {', '.join(dropped) or 'none'})")):
        side = squares[:, k]
        print(f"\nTriangulated square, mean of each pair's sides, {what}: median {1e3 * np.median(side):.3f} mm "
              f"({100 * (np.median(side) / BOARD.square - 1):+.2f} %), range {1e3 * side.min():.3f} to "
              f"{1e3 * side.max():.3f} mm ({100 * (side.min() / BOARD.square - 1):+.2f} to "
              f"{100 * (side.max() / BOARD.square - 1):+.2f} %); within 0.5 %: "
              f"{int((np.abs(side / BOARD.square - 1) <= 0.005).sum())} of {len(side)} pairs")
    print()

    print("| views | SGBM mode | pairs within 1 % (median) | median over all corners | corners with a dense range "
          "| s per pair |\n|---|---|---:|---:|---:|---:|")
    for kind in ("equirect", "pinhole"):
        pair = rectify_pair(rig, kind=kind)
        for mode in args.modes.split(","):
            per_pair, every, have, start = [], [], 0, time.perf_counter()
            for (a, ia, sparse), (_, b) in zip(rows, pairs):
                result = depth_from_pair(pair, cv2.imread(a.name), cv2.imread(b.name),
                                         SgbmSettings(num_disparities=320, mode=mode))
                uv = a.corners_px[ia].astype(np.float32)
                dense = cv2.remap(result.range, uv[:, :1], uv[:, 1:], cv2.INTER_LINEAR).ravel()
                rel = np.abs(dense - sparse) / sparse
                have += int(np.isfinite(rel).sum())
                every.append(rel)
                per_pair.append(np.nanmedian(rel) if np.isfinite(rel).any() else np.inf)
            every = np.concatenate(every)
            per_pair = np.array(per_pair)
            print(f"| {kind} | {mode} | {(per_pair <= 0.01).sum()} of {len(per_pair)} | "
                  f"{100 * np.nanmedian(every):.2f} % | {have} of {every.size} | "
                  f"{(time.perf_counter() - start) / len(rows):.1f} |", flush=True)
            worst = np.argsort(-per_pair)[:3]
            print("|  | worst pairs | " + ", ".join(f"{os.path.basename(rows[i][0].name)[12:15]}: "
                                                   f"{100 * per_pair[i]:.1f} %" for i in worst) + " | | | |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
