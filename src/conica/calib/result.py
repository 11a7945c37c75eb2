"""What a calibration returns: :class:`CalibrationResult`."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

import numpy as np

from ..bow import target_bent_points
from ..models import CameraModel
from ..targets import Checkerboard

__all__ = ["FrameReport", "CalibrationResult", "residual_statistics", "standard_deviations"]


def residual_statistics(r: np.ndarray) -> Tuple[float, Tuple[float, float]]:
    """``(rms_px, (sigma_x, sigma_y))`` of residuals ``r`` ``(M, 2)``: the RMS
    of their norms (OpenCV's "RMS") and the standard deviations of x and y
    (the paper's Table I); NaN where there are none."""
    if not r.size:
        return float("nan"), (float("nan"), float("nan"))
    return float(np.sqrt(np.mean(np.sum(r ** 2, axis=1)))), (float(np.std(r[:, 0])), float(np.std(r[:, 1])))


def standard_deviations(covariance: Optional[np.ndarray], names) -> Dict[str, float]:
    """Parameter name -> the square root of its variance in ``covariance``
    (0 for a fixed one); empty where there is no covariance."""
    if covariance is None:
        return {}
    return {n: float(np.sqrt(max(covariance[i, i], 0.0))) for i, n in enumerate(names)}


@dataclass
class FrameReport:
    name: str
    corners: int  #: corners detected
    inliers: int  #: corners used in the final solve
    rms_px: float  #: RMS residual norm of its inliers; NaN when the frame was rejected
    status: str  #: "used", or why the frame was not used


@dataclass
class CalibrationResult:
    """A calibration of one camera.

    ``sigma_px`` are the standard deviations of the x and y residuals (the
    paper's Table I); ``rms_px`` is the root mean square of the residual
    norms, OpenCV's "RMS". Both are over the corners used."""

    camera: CameraModel
    stddev: Dict[str, float]  #: parameter -> standard deviation (0 for fixed ones)
    rms_px: float
    sigma_px: Tuple[float, float]
    frames: List[FrameReport]  #: every frame that had corners, in input order
    frames_used: int
    frames_total: int  #: images (or corner-file frames) given, with or without a board
    corners_used: int
    outliers: Dict[str, object]  #: {"corners": n, "frames": n, "threshold_px": x, "rejected_frames": {...}}
    #: Ceres time of this model's outlier rounds and last solve; the initial
    #: approximation (and, for other models, the EUCM solve they start from) is not included
    solve_s: float
    board: Checkerboard
    poses: Dict[str, np.ndarray]  #: frame name -> T_cam_board (qw qx qy qz tx ty tz, conica.transforms)
    #: per corner: (frame name, id, u, v, du, dv, status) with du, dv = projected - observed
    residuals: List[tuple]
    skipped: Dict[str, str] = field(default_factory=dict)  #: inputs not used at all, and why
    fixed: Tuple[str, ...] = ()  #: the parameters held fixed: asked for, by default, or in ``held``
    #: parameters held at their start because the views do not determine them, with why
    held: Dict[str, str] = field(default_factory=dict)
    iterations: int = 0
    message: str = ""
    covariance: Optional[np.ndarray] = None  #: (N, N) of the parameters, or None (see covariance_message)
    covariance_message: str = ""  #: "ok", or why there is no covariance (and so no stddev)
    #: with ``compare``: one row per model (conica.calib.compare.compare_models)
    comparison: Optional[List[Dict[str, object]]] = None
    #: with ``model="auto"``: which model was chosen and why (conica.calib.compare.choose_model)
    choice: Optional[Dict[str, object]] = None
    #: what makes the result suspect though it may be right (conica.calib.sanity)
    warnings: List[str] = field(default_factory=list)
    #: with ``cross_validate``: the content of cross_validation.json (conica.calib.cross_validation)
    cross_validation: Optional[Dict[str, object]] = None
    #: with ``refine``: corners per pass, [{"pass": 1, "corners": n}, {"pass": 2, "corners": n, "added": k}]
    passes: List[Dict[str, int]] = field(default_factory=list)
    #: (2,) the board's bow b_x, b_y in its units (conica.bow), (K, 2) per board of a multi-board target
    #: (NaN: a board held flat); None: rigid
    bow: Optional[np.ndarray] = None
    bow_covariance: Optional[np.ndarray] = None  #: (2, 2), (K, 2, 2), or None
    bow_held: str = ""  #: why a board that could bow was solved rigid (which boards, for several), "" otherwise
    boards_held: Dict[int, str] = field(default_factory=dict)  #: per board held flat of a multi-board target, why
    #: what the bow changes: the projection difference between this camera and
    #: the rigid board's (conica.diff summary: median_px, p90_px, max_px, rotation_deg)
    bow_effect: Optional[Dict[str, float]] = None
    #: for a model with a correction field: the closed-form EUCM fitted to the
    #: camera over the covered field, for a user whose SLAM needs the closed
    #: form (conica.calib.calibrate._closed_form), and how far it projects
    #: from the camera over the covered region (median_px, p95_px, rotation_deg, covered_pixels)
    closed_form: Optional[CameraModel] = None
    closed_form_difference: Optional[Dict[str, float]] = None

    def board_points(self) -> np.ndarray:
        """``(P, 3)`` the board's points as solved: bent by its bow."""
        return target_bent_points(self.board, self.bow)
