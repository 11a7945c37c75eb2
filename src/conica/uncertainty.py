"""Projection uncertainty of a calibration: how far a pixel may move from noise in the corners.

The method is mrcal's *mean-frames* propagation (docs/calibration.md,
"Projection uncertainty", says why this one):

1. The state of the last solve is ``b = (free intrinsics, per used frame a
   rotation increment w and a translation increment dt of T_cam_board)``,
   poses perturbed on the left: ``R' = exp(w) R``, ``t' = t + dt``.
   :func:`joint_covariance` builds the Jacobian ``J`` of every inlier
   residual with respect to ``b`` (and to the board's bow, each board's of a
   multi-board target, where it was
   solved, then marginalised out) from the model's batch Jacobians
   (``CameraModel.project(..., jacobians=True)``) and returns
   ``Var(b) = sigma^2 (J^T J)^-1`` with ``sigma^2 = sum r^2 / (2 M - n)`` over
   the ``M`` inlier corners and ``n`` state entries: the noise is estimated
   from the residuals, as the C++ solver does for its intrinsics covariance.
   A model with a prior on its parameters (the splined model's penalty on
   its correction field) adds the prior's ``W^T W`` to ``J^T J``, as its
   residuals are terms of the same solve.
2. A pixel ``q`` is unprojected to the point ``p`` at a distance (or to the
   direction ``v`` at infinity). In every board frame ``i`` the point is
   fixed, ``p_i = T_cam_board_i^-1 p``: the boards do not move when the
   solution does. A perturbed solution sees it at ``p' = mean_i T'_cam_board_i
   p_i`` (at infinity the rotations alone) and projects it with its
   perturbed intrinsics. ``dq'/db`` (linear) carries ``Var(b)`` to the
   ``2 x 2`` covariance of ``q'``: :func:`projection_covariance`.
3. :func:`projection_uncertainty` is the standard deviation in the worst
   direction, the square root of the larger eigenvalue, per pixel, and
   :func:`uncertainty_map` evaluates it on a grid over the image.

:func:`naive_projection_covariance` propagates the intrinsics' (marginal)
covariance alone, ignoring that the camera frame moves with the poses: the
usual "stddev of the parameters" view, kept to show the difference.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from .bow import solved_basis
from .calib.result import CalibrationResult
from .diff import diff_grid
from .errors import CalibrationError
from .models import CameraModel
from .transforms import pose_rotation, skew

__all__ = ["JointCovariance", "UncertaintyMap", "joint_covariance", "projection_covariance",
           "projection_uncertainty", "naive_projection_covariance", "uncertainty_map", "worst_direction"]

#: State entries per board pose: rotation increment (3), translation increment (3).
POSE_DOF = 6


@dataclass
class JointCovariance:
    """``Var(b)`` of the last solve's state (see the module text)."""

    camera: CameraModel
    free: np.ndarray  #: indices of the free intrinsics in the model's parameter order
    frames: Tuple[str, ...]  #: the used frames, in the order of their pose blocks
    poses: np.ndarray  #: (F, 7) T_cam_board of those frames
    covariance: np.ndarray  #: (k + 6 F, k + 6 F), k = len(free)
    sigma_px: float  #: noise per axis estimated from the residuals
    corners: int  #: inlier corners M

    @property
    def intrinsics(self) -> np.ndarray:
        """``(N, N)`` marginal covariance of all intrinsics, zero rows and columns for the fixed ones."""
        n = len(self.camera.param_names)
        out = np.zeros((n, n))
        k = self.free.size
        out[np.ix_(self.free, self.free)] = self.covariance[:k, :k]
        return out


def _inliers(result: CalibrationResult):
    """Frame names, and per inlier corner of a used frame its frame index, board point id and residual."""
    frames = tuple(result.poses)
    index = {name: i for i, name in enumerate(frames)}
    rows = [r for r in result.residuals if r[6] == "inlier" and r[0] in index]
    frame = np.array([index[r[0]] for r in rows], dtype=np.intp)
    ids = np.array([r[1] for r in rows], dtype=np.intp)
    residual = np.array([(r[4], r[5]) for r in rows], dtype=np.float64).reshape(-1, 2)
    return frames, frame, ids, residual


def joint_covariance(result: CalibrationResult) -> JointCovariance:
    """``Var(b)`` of ``result``'s last solve. Raises CalibrationError when the
    problem is degenerate (``J^T J`` singular) or has no redundancy."""
    camera = result.camera
    frames, frame, ids, residual = _inliers(result)
    X_board = result.board_points()[ids]
    poses = np.array([result.poses[f] for f in frames])
    free = np.array([i for i, n in enumerate(camera.param_names) if n not in result.fixed], dtype=np.intp)
    basis = None if result.bow is None else solved_basis(result.board, result.bow)
    w = 0 if basis is None else basis.shape[2]  # 2 per bowing board
    k, F, M = free.size, len(frames), frame.size
    n = k + w + POSE_DOF * F
    if 2 * M <= n:
        raise CalibrationError(f"{M} corners cannot give the covariance of {n} unknowns")
    R = pose_rotation(poses)
    RX = np.einsum("mij,mj->mi", R[frame], X_board)
    X_cam = RX + poses[frame, 4:]
    _, valid, d_X, d_p = camera.project(X_cam, jacobians=True)
    if not valid.all():
        raise CalibrationError("an inlier corner does not project with the calibrated camera")
    A = d_p[:, :, free]  # (M, 2, k)
    if basis is not None:  # the bow is solved with the intrinsics: d r / d b = d_X R B
        A = np.concatenate([A, d_X @ R[frame] @ basis[ids]], axis=2)
    B = np.concatenate([-d_X @ skew(RX), d_X], axis=2)  # (M, 2, 6)
    k += w
    H = np.zeros((n, n))
    H[:k, :k] = np.einsum("mai,maj->ij", A, A)
    prior = camera.prior_jacobian()[:, free]  # the model's prior, a term of the solve like the corners'
    H[:free.size, :free.size] += prior.T @ prior
    cross = np.zeros((F, k, POSE_DOF))
    np.add.at(cross, frame, np.einsum("mai,maj->mij", A, B))
    block = np.zeros((F, POSE_DOF, POSE_DOF))
    np.add.at(block, frame, np.einsum("mai,maj->mij", B, B))
    for f in range(F):
        s = slice(k + POSE_DOF * f, k + POSE_DOF * (f + 1))
        H[:k, s] = cross[f]
        H[s, :k] = cross[f].T
        H[s, s] = block[f]
    sigma2 = float(np.sum(residual ** 2)) / (2 * M - n)
    try:
        L = np.linalg.cholesky(H)
    except np.linalg.LinAlgError:
        raise CalibrationError("the calibration's J^T J is singular: some parameter is not observed") from None
    L_inv = np.linalg.solve(L, np.eye(n))
    covariance = sigma2 * (L_inv.T @ L_inv)
    # The bows do not move a projection: marginalised out (their rows and columns dropped).
    keep = np.r_[0:free.size, free.size + w:n]
    return JointCovariance(camera=camera, free=free, frames=frames, poses=poses,
                           covariance=covariance[np.ix_(keep, keep)], sigma_px=float(np.sqrt(sigma2)), corners=M)


def _points(camera: CameraModel, uv: np.ndarray, distance: Optional[float]):
    rays, ok = camera.unproject(uv)
    return (rays if distance is None else rays * float(distance)), ok


def projection_covariance(joint: JointCovariance, uv, distance: Optional[float] = None) -> np.ndarray:
    """``(..., 2, 2)`` covariance of the projection of the point seen at
    pixels ``uv`` ``(..., 2)`` at ``distance`` metres (None: at infinity),
    mean-frames propagation; NaN where a pixel has no ray."""
    uv = np.asarray(uv, dtype=np.float64)
    lead = uv.shape[:-1]
    p, ok = _points(joint.camera, uv.reshape(-1, 2), distance)
    p = np.where(ok[:, None], p, np.array([0.0, 0.0, 1.0]))
    _, valid, d_X, d_p = joint.camera.project(p, jacobians=True)
    k, F = joint.free.size, len(joint.frames)
    S = joint.covariance
    # p' - p = C0 b_pose - [p]x E b_pose with C0 = mean_i [[t_i]x, I], E = mean_i [I, 0] (module text, step 2).
    C0 = np.zeros((3, POSE_DOF * F))
    E = np.zeros((3, POSE_DOF * F))
    for f in range(F):
        s = POSE_DOF * f
        if distance is not None:
            C0[:, s:s + 3] = skew(joint.poses[f, 4:]) / F
            C0[:, s + 3:s + 6] = np.eye(3) / F
        E[:, s:s + 3] = np.eye(3) / F
    S_ii, S_ip, S_pp = S[:k, :k], S[:k, k:], S[k:, k:]
    G = d_p[:, :, joint.free]  # (P, 2, k)
    P = skew(p)  # (P, 3, 3)
    # Var(dp') = C0 S C0^T - C0 S E^T P^T - P E S C0^T + P E S E^T P^T
    S00, S0E, SEE = C0 @ S_pp @ C0.T, C0 @ S_pp @ E.T, E @ S_pp @ E.T
    PT = np.swapaxes(P, 1, 2)
    V_pp = S00 - S0E @ PT - P @ S0E.T + P @ SEE @ PT  # (P, 3, 3)
    K_ip = (S_ip @ C0.T) - (S_ip @ E.T) @ PT  # (P, k, 3): Cov(intrinsics, dp')
    cross = G @ K_ip @ np.swapaxes(d_X, 1, 2)
    cov = G @ S_ii @ np.swapaxes(G, 1, 2) + cross + np.swapaxes(cross, 1, 2) + d_X @ V_pp @ np.swapaxes(d_X, 1, 2)
    cov[~(ok & valid)] = np.nan
    return cov.reshape(lead + (2, 2))


def naive_projection_covariance(joint: JointCovariance, uv, distance: Optional[float] = None) -> np.ndarray:
    """``(..., 2, 2)``: the intrinsics' marginal covariance alone carried to
    the pixel, the camera frame held still (module text)."""
    uv = np.asarray(uv, dtype=np.float64)
    lead = uv.shape[:-1]
    p, ok = _points(joint.camera, uv.reshape(-1, 2), distance)
    p = np.where(ok[:, None], p, np.array([0.0, 0.0, 1.0]))
    _, valid, _, d_p = joint.camera.project(p, jacobians=True)
    k = joint.free.size
    G = d_p[:, :, joint.free]
    cov = G @ joint.covariance[:k, :k] @ np.swapaxes(G, 1, 2)
    cov[~(ok & valid)] = np.nan
    return cov.reshape(lead + (2, 2))


def worst_direction(cov: np.ndarray) -> np.ndarray:
    """The standard deviation in the worst direction, ``sqrt`` of the larger
    eigenvalue, of ``(..., 2, 2)`` covariances (closed form)."""
    a, b, d = cov[..., 0, 0], cov[..., 0, 1], cov[..., 1, 1]
    return np.sqrt(np.maximum(0.5 * (a + d) + np.sqrt(0.25 * (a - d) ** 2 + b * b), 0.0))


def projection_uncertainty(result: CalibrationResult, uv, distance: Optional[float] = None,
                           joint: Optional[JointCovariance] = None) -> np.ndarray:
    """``(...)`` worst-direction standard deviation in pixels of the
    projection at pixels ``uv`` ``(..., 2)`` of a point at ``distance``
    metres (None: at infinity); ``joint`` reuses a :func:`joint_covariance`."""
    joint = joint_covariance(result) if joint is None else joint
    return worst_direction(projection_covariance(joint, uv, distance))


@dataclass
class UncertaintyMap:
    """The projection uncertainty on a grid of pixels."""

    u: np.ndarray  #: (W,) pixel columns of the grid
    v: np.ndarray  #: (H,) pixel rows
    stddev_px: np.ndarray  #: (H, W) worst-direction standard deviation, NaN where no ray
    naive_px: np.ndarray  #: (H, W) the same from the intrinsics alone
    distance: Optional[float]  #: metres, None at infinity
    sigma_px: float  #: the corner noise it assumes


def uncertainty_map(result: CalibrationResult, distance: Optional[float] = None, columns: int = 48,
                    joint: Optional[JointCovariance] = None) -> UncertaintyMap:
    """:func:`projection_uncertainty` on a grid of ``columns`` pixel columns
    over the image (rows in proportion), from pixel centre 0 to the last."""
    joint = joint_covariance(result) if joint is None else joint
    u, v = diff_grid(result.camera.size, columns)
    uv = np.stack(np.meshgrid(u, v), axis=-1)
    return UncertaintyMap(u=u, v=v, stddev_px=worst_direction(projection_covariance(joint, uv, distance)),
                          naive_px=worst_direction(naive_projection_covariance(joint, uv, distance)),
                          distance=distance, sigma_px=joint.sigma_px)
