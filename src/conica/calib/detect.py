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

An image larger than ``DETECT_MAX_SIDE`` on a side is searched in a copy
halved until it fits, and the corners found there are refined in the full
image: on a 48 MP image blurred 8 px the classic detector failed at full
resolution after 34 s and SB took 268 s and 9.4 GiB, where the copy takes
0.45 s and 0.16 GiB and the refined corners are 3 times more accurate
(docs/calibration.md, "Large images").
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

import cv2
import numpy as np

from ..targets import Checkerboard
from .orient import label_grid

__all__ = ["DETECTOR_VERSION", "DETECT_MAX_SIDE", "Detection", "detect_checkerboard", "detection_bytes",
           "working_size"]

#: Part of every cache key: change it whenever detection results (or the
#: cache entry's format, conica.calib.cache) could change.
DETECTOR_VERSION = "targets-9"

SB_FLAGS = cv2.CALIB_CB_EXHAUSTIVE | cv2.CALIB_CB_ACCURACY
CLASSIC_FLAGS = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE
#: cornerSubPix stops after this many iterations or a step below this (px).
SUBPIX_CRITERIA = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-3)
#: cornerSubPix half-window as a fraction of the shortest corner spacing, so
#: that the window never reaches the next corner; clamped to
#: [2, SUBPIX_MAX_HALF_WINDOW] px.
SUBPIX_WINDOW_FRACTION = 0.3
SUBPIX_MAX_HALF_WINDOW = 11
#: The board is searched in a copy of the image no larger than this on
#: either side; see detect_checkerboard and docs/calibration.md.
DETECT_MAX_SIDE = 2048
#: Memory findChessboardCornersSB takes, per pixel of the image it searches:
#: 210 bytes measured on textured images without a board (the worst case;
#: 1000 x 750 and 2000 x 1500), rounded up.
DETECT_BYTES_PER_PIXEL = 256
#: Below this shortest corner spacing (px) SB's corners are preferred
#: (measured on real and rendered images, docs/calibration.md).
SB_BELOW_SPACING_PX = 9.0


@dataclass(frozen=True)
class Detection:
    corners_px: np.ndarray  #: (K, 2), in the order of ids
    method: str  #: "sb" or "classic" (checkerboards), "aruco" (AprilGrid), "charuco"
    orientation: str  #: "colour" or "symmetric-rule" (conica.calib.orient), "ids" (coded boards)
    ids: Optional[np.ndarray] = None  #: (K,) board point ids; None: every point of the board, in id order

    def point_ids(self, board) -> np.ndarray:
        """The ids of the corners, ``board.ids`` where the detection has all of them."""
        return board.ids if self.ids is None else self.ids


def _shortest_spacing(corners: np.ndarray, board: Checkerboard) -> float:
    grid = corners.reshape(board.rows, board.cols, 2)
    along_row = np.linalg.norm(np.diff(grid, axis=1), axis=-1).min()
    along_col = np.linalg.norm(np.diff(grid, axis=0), axis=-1).min()
    return float(min(along_row, along_col))


def _refine(gray: np.ndarray, corners: np.ndarray, spacing: float, scale: float = 1.0) -> np.ndarray:
    """cornerSubPix with a half-window of SUBPIX_WINDOW_FRACTION of the
    corner spacing, clamped to [2, SUBPIX_MAX_HALF_WINDOW * scale] px: in an
    image ``scale`` times the one the board was found in, the same window."""
    half = int(np.clip(SUBPIX_WINDOW_FRACTION * spacing, 2, SUBPIX_MAX_HALF_WINDOW * scale))
    start = np.ascontiguousarray(corners.reshape(-1, 1, 2), dtype=np.float32)
    return cv2.cornerSubPix(gray, start, (half, half), (-1, -1), SUBPIX_CRITERIA).reshape(-1, 2)


def _find(gray: np.ndarray, board: Checkerboard) -> Optional[Tuple[np.ndarray, str]]:
    """The corners (in OpenCV's order) and the method, in one image as it is."""
    size = (board.cols, board.rows)
    found, corners = cv2.findChessboardCorners(gray, size, flags=CLASSIC_FLAGS)
    if found:
        spacing = _shortest_spacing(corners.reshape(-1, 2), board)
        sb_found, sb_corners = (cv2.findChessboardCornersSB(gray, size, flags=SB_FLAGS)
                                if spacing < SB_BELOW_SPACING_PX else (False, None))
        if sb_found:
            return sb_corners.reshape(-1, 2), "sb"
        return _refine(gray, corners, spacing), "classic"
    found, corners = cv2.findChessboardCornersSB(gray, size, flags=SB_FLAGS)
    return (corners.reshape(-1, 2), "sb") if found else None


def working_size(width: int, height: int) -> Tuple[int, int]:
    """The size of the copy the board is found in: the image halved until
    neither side exceeds DETECT_MAX_SIDE (the image itself if it fits)."""
    level = 0
    while max(width, height) > DETECT_MAX_SIDE << level:
        level += 1
    return max(1, round(width / 2 ** level)), max(1, round(height / 2 ** level))


def detection_bytes(width: int, height: int) -> int:
    """The most memory :func:`detect_checkerboard` takes on an image of this
    size beyond the image itself: the reduced copy and the search in it."""
    w, h = working_size(width, height)
    reduced = w * h if (w, h) != (width, height) else 0
    return reduced + w * h * DETECT_BYTES_PER_PIXEL


def detect_checkerboard(gray: np.ndarray, board: Checkerboard) -> Optional[Detection]:
    """The inner corners of ``board`` in the 8-bit gray image, or None.

    An image larger than DETECT_MAX_SIDE on a side is searched in a copy
    reduced by a power of two (area averaging), and the corners found there
    are refined by cornerSubPix in the full image, with the window the copy
    would have had (so up to ``SUBPIX_MAX_HALF_WINDOW`` times the reduction)."""
    h, w = gray.shape
    small_size = working_size(w, h)
    small = gray if small_size == (w, h) else cv2.resize(gray, small_size, interpolation=cv2.INTER_AREA)
    found = _find(small, board)
    if found is None:
        return None
    corners, method = found
    labelled, how = label_grid(corners, small, board)
    if small is not gray:
        # Pixel centres at integers: the small image's pixel x covers [x - 0.5, x + 0.5] * scale.
        scale = np.array([w / small_size[0], h / small_size[1]])
        labelled = (labelled + 0.5) * scale - 0.5
        spacing = _shortest_spacing(labelled, board)
        if spacing >= SB_BELOW_SPACING_PX:
            labelled = _refine(gray, labelled, spacing, float(scale.max())).astype(np.float64)
    return Detection(corners_px=labelled, method=method, orientation=how)
