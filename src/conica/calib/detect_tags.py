"""AprilGrid and ChArUco corners in one gray image, any subset of them.

**AprilGrid**: OpenCV's ``cv2.aruco.ArucoDetector`` with the grid's
dictionary (tag36h11 for Kalibr's grids) and ``markerBorderBits = 2``
decodes Kalibr's tags; the common PyPI wrappers of the UMich AprilTag
detector do not read them (issue 11). Tags with an id outside the grid and
ids seen twice (a tag that is not part of the board) are dropped. Every tag
corner is refined by ``cornerSubPix``: where two tags and the gap squares
meet, a corner is a checkerboard-like X, and the window is sized to the
tag's own scale (a fraction of its gap square's side in pixels, so it never
reaches the next edge); a corner that the refinement moves further than
``MAX_REFINE_SHIFT`` of its gap square is dropped, as Kalibr drops those
moving more than its maxSubpixDisplacement, and so is one it does not move
at all (no gradient in the window: no corner there). Then the saddle-point
fit of :mod:`conica.calib.saddle` places it, with a radius sized to the
corner's clearance in that tag's pixels, and a corner with no saddle there
is dropped.

Parameters measured on the six TUM-VI 1024 x 1024 frames (tags found, of
216): OpenCV's defaults 180, ``adaptiveThreshWinSizeStep = 4`` with
``perspectiveRemovePixelPerCell = 8`` 183; a 16-bit image stretched between
its 0.5 and 99.5 percentiles (:func:`conica.calib.images.decode_gray`)
rather than shifted to 8 bits, 180 against 158; CLAHE, a gamma of 0.5, a
2x upsampling or a 3 x 3 dilation all found fewer (67-142).

``errorCorrectionRate = 0.8`` (OpenCV's default 0.6): tag36h11 codes are at
least 11 bits apart, so OpenCV corrects up to 0.8 x 5 = 4 wrong bits rather
than 3. Bits go wrong where a tag is small or bent near a fisheye's rim:
rendered with exact truth (12 tumvi195 and 8 fisheye185 views, partial
views), the detector alone finds 64.0 % and 78.3 % of the truly visible
corners against 58.4 % and 73.9 %, with no wrong id (1.0, 5 bits: 68.5 % and
82.1 %, no wrong id either); on the TUM-VI and EuRoC frames 670 and 287
corners against 666 and 284. Random patterns decode as some tag36h11 tag at
4 bits about 2348 x 66711 / 2^36 = 0.23 % of the time (at 3 bits 0.03 %, at
5 bits 1.5 %), and one of a 6 x 6 grid's ids 36/587 of that; the smaller
rate is taken for that reason. On the 12 tumvi195 views, other settings
gained little or cost wrong ids: polygonalApproxAccuracyRate 0.05 / 0.08
60.1 % / 63.5 % with 13 / 35 wrong ids; minMarkerPerimeterRate 0.01,
minCornerDistanceRate 0.02, perspectiveRemoveIgnoredMarginPerCell 0.2 no
gain; adaptiveThreshWinSizeMax 43 58.7 %; perspectiveRemovePixelPerCell 4
54.8 %.

**ChArUco**: ``cv2.aruco.CharucoDetector`` with the board (its legacy flag
included); it interpolates the chessboard corners between the markers found
and refines them; the saddle-point fit then places each, with a radius
sized to its clearance from the markers' corners
(:func:`conica.calib.saddle.fit_clearance`) in pixels at the local scale
(the distance to the nearest other corner found, against the board's), and
drops one with no saddle there.
"""

from __future__ import annotations

from typing import Optional

import cv2
import numpy as np

from ..errors import InputError, TargetError
from ..multiboard import MultiBoard
from ..tag_boards import AprilGrid, Charuco, aruco_dictionary
from ..targets import Checkerboard
from .detect import Detection, detect_checkerboard
from .saddle import corner_clearance, fit_clearance, fit_radii, saddle_points

__all__ = ["detect_target", "detect_multiboard", "check_detectable", "detect_aprilgrid", "detect_charuco",
           "aruco_parameters", "MAX_REFINE_SHIFT"]

#: cornerSubPix half-window as a fraction of the gap square's side in pixels.
WINDOW_FRACTION = 0.4
#: A refined corner that moved further than this fraction of the gap square's side is dropped.
MAX_REFINE_SHIFT = 0.4
SUBPIX_CRITERIA = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-3)


def aruco_parameters(border_bits: int = 1) -> "cv2.aruco.DetectorParameters":
    """The detector parameters of the module text."""
    p = cv2.aruco.DetectorParameters()
    p.markerBorderBits = border_bits
    p.adaptiveThreshWinSizeStep = 4
    p.perspectiveRemovePixelPerCell = 8
    p.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_NONE
    p.errorCorrectionRate = 0.8
    return p


def _refine(gray: np.ndarray, corners: np.ndarray, gap_px: np.ndarray, clearance_px: np.ndarray):
    """Each corner refined with a window sized to its own ``gap_px`` and then
    placed by the saddle-point fit sized to its ``clearance_px``; and which
    moved little enough and have a saddle."""
    out = corners.astype(np.float32).copy()
    halves = np.clip(np.round(WINDOW_FRACTION * gap_px), 2, 15).astype(int)
    for half in np.unique(halves):
        sel = halves == half
        out[sel] = cv2.cornerSubPix(gray, np.ascontiguousarray(out[sel].reshape(-1, 1, 2)), (int(half), int(half)),
                                    (-1, -1), SUBPIX_CRITERIA).reshape(-1, 2)
    moved = np.linalg.norm(out - corners, axis=1)
    # Not moved at all: cornerSubPix found no gradient in the window (a flat
    # patch, no corner there; seen 3-4 px from the truth where a tag bends
    # near a fisheye's rim and OpenCV's quad corner lands in a gap square).
    good = (moved <= np.maximum(MAX_REFINE_SHIFT * gap_px, 0.5)) & (moved > 0)
    placed, saddle = saddle_points(gray, out, fit_radii(clearance_px))
    return placed, good & saddle


def detect_aprilgrid(gray: np.ndarray, grid: AprilGrid, dictionary: Optional[str] = None) -> Optional[Detection]:
    """The corners of the tags of ``grid`` found in the 8-bit ``gray``
    image (module text), with their ids, or None where no tag was found.
    ``dictionary`` overrides the grid's (to try another, conica.calib.board_check)."""
    detector = cv2.aruco.ArucoDetector(aruco_dictionary(dictionary or grid.dictionary),
                                       aruco_parameters(grid.border_bits))
    quads, tag_ids, _ = detector.detectMarkers(gray)
    if tag_ids is None:
        return None
    tag_ids = tag_ids.ravel()
    quads = np.asarray(quads, dtype=np.float64).reshape(-1, 4, 2)
    ids_seen, counts = np.unique(tag_ids, return_counts=True)
    keep = (tag_ids < grid.num_tags) & np.isin(tag_ids, ids_seen[counts == 1])
    if not keep.any():
        return None
    tag_ids, quads = tag_ids[keep], quads[keep][:, list(AprilGrid.OPENCV_CORNER)]
    side = np.mean(np.linalg.norm(quads - np.roll(quads, 1, axis=1), axis=2), axis=1)  # px per tag
    gap_px = np.repeat(side * grid.tag_spacing, 4)
    clearance_px = np.repeat(side * corner_clearance(grid) / grid.tag_size, 4)
    corners, good = _refine(gray, quads.reshape(-1, 2), gap_px, clearance_px)
    ids = grid.tag_corner_ids(tag_ids).ravel()
    order = np.argsort(ids[good], kind="stable")
    return Detection(corners_px=corners[good][order], method="aruco", orientation="ids", ids=ids[good][order])


def detect_charuco(gray: np.ndarray, board: Charuco, dictionary: Optional[str] = None,
                   legacy: Optional[bool] = None) -> Optional[Detection]:
    """The chessboard corners of ``board`` found in ``gray``, with OpenCV's
    ids, or None. ``dictionary`` and ``legacy`` override the board's (to
    try the alternatives, conica.calib.board_check)."""
    if dictionary is not None or legacy is not None:
        board = Charuco(board.squares_x, board.squares_y, board.square, board.marker,
                        dictionary or board.dictionary, board.legacy if legacy is None else legacy)
    detector = cv2.aruco.CharucoDetector(board.opencv_board())
    params = detector.getDetectorParameters()
    params.adaptiveThreshWinSizeStep = 4
    detector.setDetectorParameters(params)
    corners, ids, _, _ = detector.detectBoard(gray)
    if ids is None or len(ids) == 0:
        return None
    ids = ids.ravel().astype(np.int64)
    corners = np.asarray(corners, dtype=np.float64).reshape(-1, 2)
    corners, good = saddle_points(gray, corners, fit_radii(fit_clearance(board) * _px_per_m(corners, ids, board)))
    if not good.any():
        return None
    ids, corners = ids[good], corners[good]
    order = np.argsort(ids, kind="stable")
    return Detection(corners_px=corners[order], method="charuco", orientation="ids", ids=ids[order])


def _px_per_m(corners: np.ndarray, ids: np.ndarray, board: Charuco) -> np.ndarray:
    """Each found corner's local scale: pixels to the nearest other corner
    found (nearest on the board) per metre between them; NaN for a lone corner."""
    points = board.points[ids]
    if ids.size < 2:
        return np.full(ids.size, np.nan)
    d = np.linalg.norm(points[:, None] - points[None], axis=2)
    np.fill_diagonal(d, np.inf)
    nearest = np.argmin(d, axis=1)
    return np.linalg.norm(corners - corners[nearest], axis=1) / d[np.arange(ids.size), nearest]


def check_detectable(target: MultiBoard) -> None:
    """TargetError unless every board of ``target`` is an AprilGrid or a
    ChArUco board with a dictionary of its own: the tags' dictionary is what
    tells one board's corners from another's in an image."""
    seen = {}  # marker family (4x4_50 and 4x4_100 share their first 50 codes) -> board
    for k, board in enumerate(target.boards):
        if not isinstance(board, (AprilGrid, Charuco)):
            raise TargetError(f"board {k} of the multi-board target is a {board.name}: only AprilGrid and ChArUco "
                              "boards of a multi-board target are detected in images (give its corners in corner "
                              "files, .json or BabelCalib's .orpc)")
        family = board.dictionary.rsplit("_", 1)[0] if board.dictionary[0].isdigit() else board.dictionary
        if family in seen:
            raise TargetError(f"boards {seen[family]} and {k} of the multi-board target both use {family} markers "
                              f"({target.boards[seen[family]].dictionary}, {board.dictionary}), so their tags cannot "
                              "be told apart in an image; give each board a marker family of its own")
        seen[family] = k


def detect_multiboard(gray: np.ndarray, target: MultiBoard) -> Optional[Detection]:
    """Every board of ``target`` found in ``gray`` by its own detector, its
    ids offset to the target's (``target.offsets``), or None where none is."""
    check_detectable(target)
    ids, corners = [], []
    for offset, board in zip(target.offsets, target.boards):
        found = detect_target(gray, board)
        if found is not None:
            ids.append(found.point_ids(board) + offset)
            corners.append(found.corners_px)
    if not ids:
        return None
    return Detection(corners_px=np.concatenate(corners), method="multiboard", orientation="ids",
                     ids=np.concatenate(ids))


def detect_target(gray: np.ndarray, target) -> Optional[Detection]:
    """The corners of ``target`` in ``gray`` by its detector, or None;
    InputError for a target that is not detected in images (BabelCalib's
    point boards: give their corners in corner files)."""
    if isinstance(target, MultiBoard):
        return detect_multiboard(gray, target)
    if isinstance(target, Checkerboard):
        return detect_checkerboard(gray, target)
    if isinstance(target, AprilGrid):
        return detect_aprilgrid(gray, target)
    if isinstance(target, Charuco):
        return detect_charuco(gray, target)
    raise InputError(f"conica cannot detect a {target.kind} target ({target.name}) in images; give its corners "
                     "in corner files (.json or BabelCalib's .orpc)")
