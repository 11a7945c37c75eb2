"""The covered region of an image: the pixels near the corners a calibration used.

A camera model is constrained by data only where corners were observed;
elsewhere it is extrapolated. Every statistic "over the covered region"
(cross-validation, ``conica diff`` of two calibration folders, the report's
uncertainty by region) uses this one definition: a pixel of a grid is
**covered** when it lies within :data:`COVERED_PX` of an inlier corner of
*every* calibration involved (of both halves for a cross-validation diff, of
the one calibration for its report). 40 px is about one square of a typical
board seen from calibration distance: close enough that the model there is
interpolated between corners, not extrapolated beyond them.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .calib.result import CalibrationResult
from .diff import diff_grid, diff_statistics, projection_diff
from .models import CameraModel

__all__ = ["COVERED_PX", "covered_mask", "inlier_corners", "difference_from_truth"]

#: A grid pixel within this many pixels of a used corner is covered.
COVERED_PX = 40.0
#: Grid pixels per chunk of the distance computation (memory bound, not a tuning knob).
_CHUNK = 512


def inlier_corners(result: CalibrationResult) -> np.ndarray:
    """``(M, 2)`` pixels of the corners ``result`` used (its inliers)."""
    return np.array([(r[2], r[3]) for r in result.residuals if r[6] == "inlier"], dtype=np.float64).reshape(-1, 2)


def _near(grid: np.ndarray, corners: np.ndarray, radius: float) -> np.ndarray:
    near = np.zeros(grid.shape[0], dtype=bool)
    if not corners.size:
        return near
    for s in range(0, grid.shape[0], _CHUNK):
        d2 = np.sum((grid[s:s + _CHUNK, None, :] - corners[None, :, :]) ** 2, axis=2)
        near[s:s + _CHUNK] = np.min(d2, axis=1) <= radius * radius
    return near


def covered_mask(u: np.ndarray, v: np.ndarray, corner_sets: Sequence[np.ndarray],
                 radius: float = COVERED_PX) -> np.ndarray:
    """``(len(v), len(u))`` bool: the pixels of the grid of columns ``u`` and
    rows ``v`` within ``radius`` pixels of a corner of every ``(M, 2)`` set
    of ``corner_sets`` (module text)."""
    uu, vv = np.meshgrid(np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64))
    grid = np.stack([uu.ravel(), vv.ravel()], axis=-1)
    mask = np.ones(grid.shape[0], dtype=bool)
    for corners in corner_sets:
        mask &= _near(grid, np.asarray(corners, dtype=np.float64).reshape(-1, 2), radius)
    return mask.reshape(uu.shape)


def difference_from_truth(truth: CameraModel, result: CalibrationResult, columns: int = 128) -> dict:
    """How far ``result``'s camera is from the ``truth`` (a synthetic
    dataset's true camera) where its corners constrained it: the
    :func:`conica.diff.diff_statistics` (``median_px``, ``p95_px``, ...) of
    their projection difference at infinity over the covered region, after
    the best rotation fitted on that region: the cross-validation's measure,
    with the truth as one side. A rotation fitted over the whole image would
    also answer to where no corner constrained the camera."""
    u, v = diff_grid(truth.size, columns)
    covered = covered_mask(u, v, [inlier_corners(result)])
    return diff_statistics(projection_diff(truth, result.camera, columns=columns, fit_on=covered), covered)
