"""The calibration solver from Python: one call into ``conica._core`` per fit.

:func:`robust_fit` is the whole robust fit of the C++ solver
(``cpp/include/conica/calib/solve.hpp``): rounds of outlier rejection with
Ceres' Huber loss, frame rejection, a last least-squares solve on the inliers
and the covariance of the intrinsics. :func:`least_squares` is one solve without
a robust loss on a given set of corners (the corners every model of a
comparison is fitted on). :func:`fit_poses` solves the poses of
frames with the camera held fixed (the held-out frames of a
cross-validation fold, all in one solve). Both return what C++ computed;
nothing is recomputed here. The solver runs on one thread, so the same
data give the same bits (conica/calib/solve.hpp, SolveOptions::threads).

Observations cross as the problem's smallest case: camera 0, target 0, one
view per frame, keys ``(camera, frame, target, point)``; poses as rows
``qw qx qy qz tx ty tz`` (:mod:`conica.transforms`), NaN rows for frames
with no pose.

A fit's ``bow`` argument is the board's bow (:mod:`conica.bow`): None
for a rigid board, else ``(b_x, b_y)`` (``(K, 2)``, one row per board, for
a multi-board target; a NaN row holds that board flat), the start of a bow
solved with everything else (held there by :func:`fit_poses`). A target
that cannot bow is always rigid.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence

import numpy as np

from .. import _core
from ..bow import BOW_SIZE, bow_groups, bow_rows, is_multiboard, target_basis
from ..errors import CalibrationError
from ..models import CameraModel
from ..transforms import POSE_SIZE
from .observations import Observations

__all__ = ["Fit", "STATUS_NAMES", "robust_fit", "least_squares", "fit_poses"]

#: The C++ solver's PointStatus codes, by value.
STATUS_NAMES = ("inlier", "outlier", "invalid", "frame-rejected")


@dataclass
class Fit:
    camera: CameraModel
    poses: np.ndarray  #: (F, 7) T_cam_board, NaN rows for frames not used
    residuals: np.ndarray  #: (M, 2) projected - observed in obs.flat() order, NaN where invalid or not used
    status: np.ndarray  #: (M,) uint8 index into STATUS_NAMES
    frame_rejected: List[str]  #: per frame, why it was rejected ("" where used or never posed)
    threshold_px: float
    rounds: int
    solve_s: float  #: Ceres time of every round and the last solve
    converged: bool
    message: str
    iterations: int
    covariance: Optional[np.ndarray]  #: (N, N) of the intrinsics, or None
    covariance_message: str
    #: parameters held at their start because the views do not determine them, with why (seeds.observable_fit)
    held: Dict[str, str] = field(default_factory=dict)
    #: (2,) the board's solved bow b_x, b_y, (K, 2) a multi-board target's (NaN: a board held flat);
    #: None for a rigid board
    bow: Optional[np.ndarray] = None
    bow_covariance: Optional[np.ndarray] = None  #: (2, 2), (K, 2, 2), or None
    #: why the board (or which boards) was solved rigid where it could bow (seeds.Seeds), "" otherwise
    bow_held: str = ""
    #: per board held flat on a multi-board target, why (seeds.Seeds)
    boards_held: Dict[int, str] = field(default_factory=dict)

    @property
    def frames_used(self) -> np.ndarray:
        """(F,) bool: the frames in the final solve."""
        return ~np.isnan(self.poses[:, 0])


def _problem(camera: CameraModel, fixed: Sequence[str], obs: Observations, poses: np.ndarray,
             bow: Optional[np.ndarray], solve_bow: bool = True) -> dict:
    frame_index, point_index, uv = obs.flat()
    keys = np.zeros((uv.shape[0], 4), dtype=np.int32)
    keys[:, 1], keys[:, 3] = frame_index, point_index
    problem = dict(cameras=[camera._impl], fixed=[list(fixed)], T_cam_rig=np.array([[1.0, 0, 0, 0, 0, 0, 0]]),
                   targets=[np.ascontiguousarray(obs.board.points)], num_frames=len(obs.frames), keys=keys,
                   uv=np.ascontiguousarray(uv),
                   T_rig_target=np.ascontiguousarray(poses, dtype=np.float64).reshape(-1, POSE_SIZE))
    problem.update(bow_arguments(obs.board, bow, solve_bow))
    return problem


def bow_arguments(target, bow: Optional[np.ndarray], solve_bow: bool = True) -> dict:
    """The solver's arguments for the bow ``bow`` of ``target`` (the module
    text; {} for a rigid one): its basis, one bow group per bowing board
    (a board held flat, a NaN row, gets a zero basis, and its points join
    group 0, which they then do not move) and the start."""
    basis = None if bow is None else target_basis(target)
    if basis is None:
        return {}
    rows = bow_rows(bow)
    bowing = ~np.isnan(rows).any(axis=1)
    board = bow_groups(target)
    board = np.zeros(len(basis), dtype=np.int64) if board is None else board
    group = (np.cumsum(bowing) - 1)[board]
    group[~bowing[board]] = 0
    basis = np.where(bowing[board][:, None, None], basis, 0.0)
    out = dict(bow_basis=[np.ascontiguousarray(basis)], solve_bow=solve_bow, bow=np.ascontiguousarray(rows[bowing]))
    if is_multiboard(target):
        out["bow_group"] = [np.ascontiguousarray(group, dtype=np.int32)]
    return out


def _camera(out: dict, like: CameraModel) -> CameraModel:
    return type(like).from_params(np.asarray(out["cameras"][0].params), size=like.size)


def solved_bow(out: dict, problem: dict, bow: Optional[np.ndarray]) -> dict:
    """The Fit fields of the bow solved from the start ``bow`` by the solve
    of ``problem`` (none for a rigid board): ``(2,)`` and ``(2, 2)`` for a
    planar board, ``(K, 2)`` and ``(K, 2, 2)`` for K boards, NaN for a board
    held flat; the covariance None where the solve computed none, NaN for a
    board it has none of."""
    if "bow_basis" not in problem:
        return {}
    bowing = ~np.isnan(bow_rows(bow)).any(axis=1)
    bow = np.full((len(bowing), BOW_SIZE), np.nan)
    bow[bowing] = np.asarray(out["bow"])
    computed = out["bow_covariance"]
    cov = None
    if any(c is not None for c in computed):  # NaN for a board none of whose corners was used
        cov = np.full((len(bowing), BOW_SIZE, BOW_SIZE), np.nan)
        cov[np.flatnonzero(bowing)[[c is not None for c in computed]]] = [c for c in computed if c is not None]
    if "bow_group" not in problem:  # a planar board: one bow
        return dict(bow=bow[0], bow_covariance=None if cov is None else cov[0])
    return dict(bow=bow, bow_covariance=cov)



def robust_fit(camera: CameraModel, poses: np.ndarray, obs: Observations, *, fixed: Sequence[str] = (),
               inliers: Optional[np.ndarray] = None, max_iterations: int = 100,
               bow: Optional[np.ndarray] = None) -> Fit:
    """The robust fit of ``camera``, the frames' ``poses`` (NaN rows: not
    used) and the board's ``bow`` (module text) on ``obs``; ``inliers``
    ``(M,)`` is the starting classification (default: every corner). Raises
    CalibrationError when fewer than 3 frames can be fitted, ValueError for bad input."""
    problem = _problem(camera, fixed, obs, poses, bow)
    try:
        out = _core.robust_fit(**problem, inliers=inliers, max_iterations=max_iterations)
    except _core.CalibrationFailure as e:
        raise CalibrationError(str(e)) from None
    cov = out["covariance"][0]
    return Fit(camera=_camera(out, camera), poses=np.asarray(out["T_rig_target"]),
               residuals=np.asarray(out["residuals"]), status=np.asarray(out["status"]),
               frame_rejected=list(out["view_rejected"]), threshold_px=float(out["threshold_px"][0]),
               rounds=int(out["rounds"]), solve_s=float(out["solve_s"]), converged=bool(out["converged"]),
               message=str(out["message"]), iterations=int(out["iterations"]),
               covariance=None if cov is None else np.asarray(cov),
               covariance_message=str(out["covariance_message"][0]), **solved_bow(out, problem, bow))


def least_squares(camera: CameraModel, poses: np.ndarray, obs: Observations, use: np.ndarray, like: Fit, *,
                  fixed: Sequence[str] = (), max_iterations: int = 100, bow: Optional[np.ndarray] = None) -> Fit:
    """One solve without a robust loss of ``camera``, the frames' ``poses``
    (NaN rows: not solved) and the board's ``bow`` from the corners in
    ``use`` ``(M,)``, which must project from the start; ``like``, the fit
    that chose them, gives the status, frame rejections and threshold.
    ValueError when a corner in ``use`` does not project from the start."""
    problem = _problem(camera, fixed, obs, poses, bow)
    out = _core.solve(**problem, use=use, loss="none", max_iterations=max_iterations)
    cov = out["covariance"][0]
    return Fit(camera=_camera(out, camera), poses=np.asarray(out["T_rig_target"]),
               residuals=np.asarray(out["residuals"]), status=like.status, frame_rejected=list(like.frame_rejected),
               threshold_px=like.threshold_px, rounds=0, solve_s=float(out["solve_s"]),
               converged=bool(out["converged"]), message=str(out["message"]), iterations=int(out["iterations"]),
               covariance=None if cov is None else np.asarray(cov),
               covariance_message=str(out["covariance_message"][0]), **solved_bow(out, problem, bow))


def fit_poses(camera: CameraModel, poses: np.ndarray, obs: Observations, use: np.ndarray,
              bow: Optional[np.ndarray] = None) -> np.ndarray:
    """The residuals ``(M, 2)`` of ``obs`` after one Huber solve of the
    frames' ``poses`` (NaN rows: not solved) from the corners in ``use`` with
    ``camera`` and the board's ``bow`` fixed; NaN where a corner does not
    project or its frame has no pose."""
    problem = _problem(camera, camera.param_names, obs, poses, bow, solve_bow=False)
    out = _core.solve(**problem, use=use, compute_covariance=False)
    return np.asarray(out["residuals"])
