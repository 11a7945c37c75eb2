"""Checkerboard corners in one gray image.

OpenCV's classic ``findChessboardCorners`` refined by ``cornerSubPix`` first,
then, where it finds nothing, the sector-based ``findChessboardCornersSB``
with ``CALIB_CB_EXHAUSTIVE | CALIB_CB_ACCURACY``. The order is measured
(docs/calibration.md, "Corner detection"): on rendered images with exact
corners the classic detector with a window scaled to the squares is as
accurate as SB through a normal lens (0.037 against 0.040 px mean error)
and nearly three times more accurate through a 185° fisheye (0.037 against
0.103 px), finds more boards in our real fisheye sets, and takes 0.02 s an
image against SB's 0.1-0.6 s. Where the squares are tiny (corners closer
than ``SB_BELOW_SPACING_PX``) cornerSubPix's 5 x 5 px window is no longer
accurate and SB's corners are used when it finds the board: on
mei_parabolic_omni this cut the outliers from 64 to 3 of 480 corners, and it
changes nothing on the sets with larger squares. The grid is then given the
board's ids (:func:`conica.calib.orient.label_grid`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import cv2
import numpy as np

from ..targets import Checkerboard
from .orient import label_grid

__all__ = ["DETECTOR_VERSION", "Detection", "detect_checkerboard"]

#: Part of every cache key: change it whenever detection results (or the
#: cache entry's format, conica.calib.cache) could change.
DETECTOR_VERSION = "checkerboard-5"

SB_FLAGS = cv2.CALIB_CB_EXHAUSTIVE | cv2.CALIB_CB_ACCURACY
CLASSIC_FLAGS = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE
#: cornerSubPix stops after this many iterations or a step below this (px).
SUBPIX_CRITERIA = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-3)
#: cornerSubPix half-window as a fraction of the shortest corner spacing, so
#: that the window never reaches the next corner; clamped to [2, 11] px.
SUBPIX_WINDOW_FRACTION = 0.3
#: Below this shortest corner spacing (px) SB's corners are preferred
#: (measured on real and rendered images, docs/calibration.md).
SB_BELOW_SPACING_PX = 9.0


@dataclass(frozen=True)
class Detection:
    corners_px: np.ndarray  #: (cols * rows, 2), in board id order
    method: str  #: "sb" or "classic"
    orientation: str  #: "colour" or "symmetric-rule" (conica.calib.orient)


def _shortest_spacing(corners: np.ndarray, board: Checkerboard) -> float:
    grid = corners.reshape(board.rows, board.cols, 2)
    along_row = np.linalg.norm(np.diff(grid, axis=1), axis=-1).min()
    along_col = np.linalg.norm(np.diff(grid, axis=0), axis=-1).min()
    return float(min(along_row, along_col))


def detect_checkerboard(gray: np.ndarray, board: Checkerboard) -> Optional[Detection]:
    """The inner corners of ``board`` in the 8-bit gray image, or None."""
    size = (board.cols, board.rows)
    found, corners = cv2.findChessboardCorners(gray, size, flags=CLASSIC_FLAGS)
    method = "classic"
    if found:
        spacing = _shortest_spacing(corners.reshape(-1, 2), board)
        sb_found, sb_corners = (cv2.findChessboardCornersSB(gray, size, flags=SB_FLAGS)
                                if spacing < SB_BELOW_SPACING_PX else (False, None))
        if sb_found:
            corners, method = sb_corners, "sb"
        else:
            half = int(np.clip(SUBPIX_WINDOW_FRACTION * spacing, 2, 11))
            corners = cv2.cornerSubPix(gray, corners, (half, half), (-1, -1), SUBPIX_CRITERIA)
    else:
        found, corners = cv2.findChessboardCornersSB(gray, size, flags=SB_FLAGS)
        method = "sb"
        if not found:
            return None
    labelled, how = label_grid(corners.reshape(-1, 2), gray, board)
    return Detection(corners_px=labelled, method=method, orientation=how)
