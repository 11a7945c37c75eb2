"""The refinement pass with the camera model: corners the detector missed.

After a first calibration, every board point of every used frame is
projected through the solved camera at the frame's pose. Where a point the
detector did not report lands inside the image (``EDGE_MARGIN_PX`` from the
border) with a valid projection, ``cornerSubPix`` refines it from the
prediction with a window sized to the local scale: ``WINDOW_FRACTION`` of
the corner's clearance (the distance from a corner to the nearest edge that
is not one of its own: an AprilGrid's gap square or its tag's 2-bit border,
whichever is smaller; a checkerboard's square; a ChArUco board's gap between
square and marker), in pixels from the projection of the point's nearest
neighbour on the board. A corner the refinement moves further than
``MAX_SHIFT`` of that window is not taken. Then the saddle-point fit of
:mod:`conica.calib.saddle` places each AprilGrid and ChArUco corner (as
the detector does), with a radius sized to the same clearance, and one with
no saddle there is not taken either; a checkerboard's corners stay as
cornerSubPix put them, as its detector leaves them. Where the window would
be under 2 px (a ChArUco gap near a 195-degree rim is about a pixel wide),
cornerSubPix has nothing to work with and the saddle fit starts from the
prediction itself; a checkerboard corner there is not taken. Last, a corner
is taken only within ``max(MAX_PREDICTION_ERROR_PX, MAX_PREDICTION_ERROR_RMS
x`` the first solve's RMS) of its prediction: the model predicts to about
its residuals (0.03-0.05 px on renders, within 0.53 px on the TUM-VI
frames), and a fit that walked further has found another edge, such as the
image circle's (three wrong ids of 5528 on rendered fisheye185 AprilGrid
views, 3.7-7.9 px from their truth). The new corners join the frame
and the camera is solved again by the caller; this is where a fisheye's
rim gets corners whose tags the detector could not decode, as
TartanCalib's iterative refinement does.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import cv2
import numpy as np

from ..tag_boards import AprilGrid, Charuco
from ..transforms import transform
from .images import ImageReadError, read_gray
from .observations import Frame, Observations
from .result import CalibrationResult
from .saddle import corner_clearance, fit_radii, saddle_points

__all__ = ["refine_with_model", "Refinement"]

WINDOW_FRACTION = 0.4
MAX_SHIFT = 0.5
EDGE_MARGIN_PX = 4.0
MAX_PREDICTION_ERROR_PX = 1.0
MAX_PREDICTION_ERROR_RMS = 5.0
SUBPIX_CRITERIA = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-3)


@dataclass
class Refinement:
    observations: Observations
    found: int  #: corners the first pass had
    added: int  #: corners this pass added


def _nearest_neighbours(points: np.ndarray) -> np.ndarray:
    d = np.linalg.norm(points[:, None] - points[None], axis=2)
    np.fill_diagonal(d, np.inf)
    return np.argmin(d, axis=1)


def _subpixel(gray: np.ndarray, predicted: np.ndarray, half: int):
    """``(corners, moved)``: ``predicted`` ``(N, 2)`` refined by cornerSubPix in
    a window of ``half``, and which of them it moved by a plausible amount;
    under 2 px the predictions themselves, all taken (module text)."""
    if half < 2:
        return predicted.copy(), np.ones(len(predicted), dtype=bool)
    start = predicted.astype(np.float32).reshape(-1, 1, 2)
    refined = cv2.cornerSubPix(gray, start.copy(), (half, half), (-1, -1),
                               SUBPIX_CRITERIA).reshape(-1, 2).astype(np.float64)
    shift = np.linalg.norm(refined - predicted, axis=1)
    return refined, (shift <= MAX_SHIFT * half) & (shift > 0)  # unmoved: no gradient, no corner


def refine_with_model(obs: Observations, result: CalibrationResult,
                      log: Callable[[str], None] = lambda message: None) -> Refinement:
    """``obs`` with the corners the model predicts and the image confirms
    added to every frame ``result`` used (module text)."""
    board, camera = obs.board, result.camera
    clearance = corner_clearance(board)
    saddle_fit = isinstance(board, (AprilGrid, Charuco))
    points = board.points
    neighbour = _nearest_neighbours(points)
    spacing_m = np.linalg.norm(points - points[neighbour], axis=1)
    w, h = obs.image_size
    max_error = max(MAX_PREDICTION_ERROR_PX, MAX_PREDICTION_ERROR_RMS * result.rms_px)
    frames, added = [], 0
    for frame in obs.frames:
        pose = result.poses.get(frame.name)
        if pose is None:
            frames.append(frame)
            continue
        uv, valid = camera.project(transform(pose, result.board_points()))
        missing = np.ones(board.num_points, dtype=bool)
        missing[frame.ids] = False
        inside = valid & (uv[:, 0] >= EDGE_MARGIN_PX) & (uv[:, 0] <= w - 1 - EDGE_MARGIN_PX) \
            & (uv[:, 1] >= EDGE_MARGIN_PX) & (uv[:, 1] <= h - 1 - EDGE_MARGIN_PX)
        todo = np.where(missing & inside & valid[neighbour])[0]
        if todo.size == 0:
            frames.append(frame)
            continue
        try:
            gray = read_gray(frame.name)[0]
        except ImageReadError as e:
            log(f"{frame.name}: not refined ({e})")
            frames.append(frame)
            continue
        px_per_m = np.linalg.norm(uv[todo] - uv[neighbour[todo]], axis=1) / spacing_m[todo]
        halves = np.minimum(np.round(WINDOW_FRACTION * clearance * px_per_m), 15).astype(int)
        keep = (halves >= 2) | saddle_fit
        todo, halves, px_per_m = todo[keep], halves[keep], px_per_m[keep]
        radii = fit_radii(clearance * px_per_m)
        new_ids, new_uv = [], []
        for half in np.unique(halves):
            sel = todo[halves == half]
            refined, ok = _subpixel(gray, uv[sel], int(half))
            if saddle_fit:
                refined, saddle = saddle_points(gray, refined, radii[halves == half])
                ok &= saddle
            ok &= np.linalg.norm(refined - uv[sel], axis=1) <= max_error
            new_ids.append(sel[ok])
            new_uv.append(refined[ok])
        ids = np.concatenate([frame.ids, *new_ids])
        corners = np.concatenate([frame.corners_px, *new_uv])
        order = np.argsort(ids, kind="stable")
        added += ids.size - frame.ids.size
        frames.append(Frame(frame.name, ids[order], corners[order]))
    refined = Observations(obs.image_size, board, frames, dict(obs.skipped), list(obs.no_board))
    return Refinement(refined, obs.num_corners, added)
