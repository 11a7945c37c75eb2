"""The joint optimisation with outlier rejection, in rounds.

Each round solves eq. 52 with Ceres' Huber loss (quadratic up to
``LOSS_SCALE_PX``) on the current inliers, then re-classifies every corner of
the frames still in use with the new camera and poses:

- a corner is an outlier when its residual norm exceeds
  ``max(OUTLIER_SIGMAS * sigma, MIN_OUTLIER_PX)``, sigma being the robust
  per-axis standard deviation of the inliers' residuals (1.4826 times the
  median absolute residual); for Gaussian noise a norm above 4 sigma has
  probability exp(-8) = 0.03 %, so good corners are almost never dropped;
- a corner that does not project with the model is an outlier too;
- a frame is rejected when fewer than half its corners (or fewer than
  ``MIN_FRAME_CORNERS``) remain inliers: its pose did not fit, which is
  what a mislabelled or wrongly detected board looks like.

Rounds stop when the classification no longer changes, or after
``MAX_ROUNDS``. A last solve without the robust loss on the inliers gives
the least-squares estimate and its covariance (scaled by the residual
variance, see ``conica/calib/solve.hpp``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Optional, Sequence

import numpy as np

from ..errors import CalibrationError
from ..models import CameraModel
from .observations import Frame, Observations
from .poses import transform
from .solve import Solution, solve

__all__ = ["RobustFit", "robust_solve", "frame_residuals"]

LOSS_SCALE_PX = 1.0
OUTLIER_SIGMAS = 4.0
MIN_OUTLIER_PX = 1.0
MIN_FRAME_CORNERS = 6
MAX_ROUNDS = 5
#: Factor from the median absolute deviation of a zero-mean Gaussian to its sigma.
MAD_TO_SIGMA = 1.4826


@dataclass
class RobustFit:
    solution: Solution  #: the last, non-robust solve on the inliers
    frames_used: np.ndarray  #: (F,) bool over the frames given
    inliers: list  #: per frame given, (K,) bool over its corners
    residuals: list  #: per frame given, (K, 2) projected - observed at the solution (NaN: invalid)
    poses: np.ndarray  #: (F, 7), NaN rows for rejected frames
    rejected_frames: Dict[str, str]  #: frame name -> why
    threshold_px: float
    rounds: int
    solve_s: float  #: Ceres time of every round and the last solve


def frame_residuals(camera: CameraModel, pose: np.ndarray, frame: Frame, board_points: np.ndarray) -> np.ndarray:
    """Projected minus observed pixels of one frame's corners, NaN where invalid."""
    uv, _ = camera.project(transform(pose, board_points[frame.ids]))
    return uv - frame.corners_px


def _subset(obs: Observations, use: np.ndarray, inliers: list) -> Observations:
    frames = [Frame(f.name, f.ids[m], f.corners_px[m]) for f, u, m in zip(obs.frames, use, inliers) if u]
    return Observations(obs.image_size, obs.board, frames)


def robust_solve(camera: CameraModel, poses: np.ndarray, obs: Observations, *, fixed: Sequence[str] = (),
                 inliers: Optional[list] = None, max_iterations: int = 100, threads: int = 2) -> RobustFit:
    """See the module text. ``inliers`` (per frame, bool per corner) gives a
    starting classification (default: all corners in); raises CalibrationError
    when fewer than 3 frames survive."""
    n = len(obs.frames)
    use = ~np.isnan(poses[:, 0])
    inliers = [np.ones(f.ids.size, dtype=bool) for f in obs.frames] if inliers is None else [m.copy() for m in inliers]
    poses = poses.copy()
    rejected: Dict[str, str] = {}
    threshold = MIN_OUTLIER_PX
    rounds, seconds = 0, 0.0
    while True:
        _require_frames(use, obs)
        rounds += 1
        active = np.where(use)[0]
        sol = solve(camera, poses[active], _subset(obs, use, inliers), fixed=fixed, loss="huber",
                    loss_scale_px=LOSS_SCALE_PX, max_iterations=max_iterations, compute_covariance=False,
                    threads=threads)
        seconds += sol.solve_s
        camera, poses[active] = sol.camera, sol.poses
        residuals = [frame_residuals(camera, poses[k], obs.frames[k], obs.board.points) if use[k] else None
                     for k in range(n)]
        inlier_res = np.concatenate([residuals[k][inliers[k]] for k in active])
        inlier_res = inlier_res[np.isfinite(inlier_res).all(axis=1)]
        sigma = MAD_TO_SIGMA * float(np.median(np.abs(inlier_res))) if inlier_res.size else np.inf
        threshold = max(OUTLIER_SIGMAS * sigma, MIN_OUTLIER_PX)
        changed = False
        for k in active:
            norm = np.linalg.norm(residuals[k], axis=1)
            new = np.isfinite(norm) & (norm <= threshold)
            if new.sum() < max(MIN_FRAME_CORNERS, 0.5 * new.size):
                use[k] = False
                rejected[obs.frames[k].name] = (f"pose fit failed: {int(new.sum())} of {new.size} corners "
                                                f"within {threshold:.2f} px")
                changed = True
            elif not np.array_equal(new, inliers[k]):
                inliers[k] = new
                changed = True
        if not changed or rounds >= MAX_ROUNDS:
            break
    _require_frames(use, obs)
    active = np.where(use)[0]
    final = solve(camera, poses[active], _subset(obs, use, inliers), fixed=fixed, loss="none",
                  max_iterations=max_iterations, compute_covariance=True, threads=threads)
    poses[active] = final.poses
    poses[~use] = np.nan
    residuals = [frame_residuals(final.camera, poses[k], obs.frames[k], obs.board.points) if use[k]
                 else np.full((obs.frames[k].ids.size, 2), np.nan) for k in range(n)]
    return RobustFit(final, use, inliers, residuals, poses, rejected, threshold, rounds, seconds + final.solve_s)


def _require_frames(use: np.ndarray, obs: Observations) -> None:
    if use.sum() < 3:
        raise CalibrationError(f"only {int(use.sum())} of {len(obs.frames)} frames could be fitted; "
                           "a calibration needs at least 3")
