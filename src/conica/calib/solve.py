"""One call of the Ceres solver (eq. 52, ``conica._core.solve_calibration``)
on :class:`~conica.calib.observations.Observations`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from .. import _core
from ..models import MODELS, CameraModel
from .observations import Observations

__all__ = ["Solution", "solve"]


@dataclass
class Solution:
    camera: CameraModel
    poses: np.ndarray  #: (F, 7) T_cam_board
    residuals: np.ndarray  #: (M, 2) projected - observed, NaN where invalid; frames in order
    valid: np.ndarray  #: (M,) bool
    covariance: Optional[np.ndarray]  #: (N, N) of the intrinsics, scaled by the residual variance
    covariance_message: str
    converged: bool
    message: str
    iterations: int
    solve_s: float
    initial_cost: float
    final_cost: float


def solve(camera: CameraModel, poses: np.ndarray, obs: Observations, *, fixed: Sequence[str] = (),
          fix_poses: bool = False, loss: str = "huber", loss_scale_px: float = 1.0, max_iterations: int = 100,
          compute_covariance: bool = True, threads: int = 2) -> Solution:
    """Refines ``camera`` and the frames' ``poses`` from ``obs``; every corner
    must project at the start (the solver raises ValueError otherwise)."""
    frame_index, point_index, uv = obs.flat()
    out = _core.solve_calibration(
        camera.model, np.ascontiguousarray(camera.params, dtype=np.float64), list(fixed),
        np.ascontiguousarray(obs.board.points), frame_index, point_index, np.ascontiguousarray(uv),
        np.ascontiguousarray(poses, dtype=np.float64), loss=loss, loss_scale_px=float(loss_scale_px),
        max_iterations=int(max_iterations), fix_poses=fix_poses, compute_covariance=compute_covariance,
        threads=int(threads))
    cov = out["covariance"]
    return Solution(
        camera=MODELS[camera.model].from_params(np.asarray(out["params"]), size=camera.size),
        poses=np.asarray(out["poses"]), residuals=np.asarray(out["residuals"]), valid=np.asarray(out["valid"]),
        covariance=None if cov is None else np.asarray(cov), covariance_message=str(out["covariance_message"]),
        converged=bool(out["converged"]), message=str(out["message"]), iterations=int(out["iterations"]),
        solve_s=float(out["solve_s"]), initial_cost=float(out["initial_cost"]), final_cost=float(out["final_cost"]))
