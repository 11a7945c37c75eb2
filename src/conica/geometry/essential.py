"""Epipolar geometry on bearing vectors: the essential matrix and the
relative pose of two calibrated cameras.

With X_b = R_b_a X_a + t_b_a, the rays x_a, x_b of one point and the baseline
are coplanar:

    x_b^T E_b_a x_a = 0,   E_b_a = [t_b_a]x R_b_a.

The constraint holds for rays in any direction, so it covers fields of view
beyond 180 deg, where OpenCV's findEssentialMat (pinhole-normalised points
x/z, y/z) cannot go. The linear solver is the 8-point algorithm on
conditioned rays; the cheirality check triangulates along the rays (depths
> 0 along both), not by the sign of z.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, List, Optional, Tuple

import numpy as np

from ..transforms import skew
from ._checks import ray_pairs, unit_rays
from .lifting import conditioned, conditioning
from .ransac import Seed, fit_pairs
from .triangulation import ray_depths

__all__ = ["EssentialEstimate", "RelativePose", "estimate_essential", "essential_errors", "essential_from_pose",
           "pose_candidates", "relative_pose"]

#: The 8-point system's 8th singular value below this fraction of the
#: largest means a null space of dimension > 1 (to double precision): a
#: planar scene, no translation, or fewer than eight distinct points.
_RANK_RATIO = 1e-9


@dataclass(frozen=True)
class EssentialEstimate:
    E_b_a: np.ndarray  #: 3 x 3 with singular values (1, 1, 0)
    inliers: np.ndarray  #: (n,) bool; all True without RANSAC


@dataclass(frozen=True)
class RelativePose:
    R_b_a: np.ndarray  #: rotation from camera a to camera b
    t_b_a: np.ndarray  #: unit translation (the scale is not observable from two views)
    E_b_a: np.ndarray
    inliers: np.ndarray  #: (n,) bool: consistent with E and in front of both cameras


def essential_from_pose(R_b_a: Any, t_b_a: Any) -> np.ndarray:
    """E_b_a = [t_b_a]x R_b_a."""
    return skew(np.asarray(t_b_a, dtype=np.float64)) @ np.asarray(R_b_a, dtype=np.float64)


def _eight_point(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    Ta, Tb = conditioning(a, "rays_a"), conditioning(b, "rays_b")
    ca, cb = conditioned(a, Ta), conditioned(b, Tb)
    A = np.einsum("ni,nj->nij", cb, ca).reshape(len(a), 9)  # x_b^T E x_a = sum_ij b_i E_ij a_j
    _, s, Vt = np.linalg.svd(A, full_matrices=True)
    if len(s) < 8 or not s[7] > _RANK_RATIO * s[0]:
        raise ValueError("the correspondences do not determine an essential matrix (fewer than eight distinct "
                         "points, a planar scene, or no translation between the cameras)")
    E = Tb.T @ Vt[-1].reshape(3, 3) @ Ta  # undo the conditioning, then project onto the essential matrices
    U, _, Vt = np.linalg.svd(E)
    return U @ np.diag([1.0, 1.0, 0.0]) @ Vt


def essential_errors(E_b_a: Any, rays_a: Any, rays_b: Any) -> np.ndarray:
    """Per correspondence, the larger of the angles (radians) between x_b and
    the epipolar plane of x_a (normal E x_a) and between x_a and that of x_b
    (normal E^T x_b). A ray along the baseline has no epipolar plane and
    error 0."""
    E = np.asarray(E_b_a, dtype=np.float64)
    a, b = unit_rays(rays_a, "rays_a"), unit_rays(rays_b, "rays_b")
    residual = np.abs(np.einsum("ni,ij,nj->n", b, E, a))
    out = np.zeros(len(a))
    for normal in (a @ E.T, b @ E):
        length = np.linalg.norm(normal, axis=1)
        ok = length > 0
        out[ok] = np.maximum(out[ok], np.arcsin(np.minimum(residual[ok] / length[ok], 1.0)))
    return out


def estimate_essential(rays_a: Any, rays_b: Any, ransac_threshold: Optional[float] = None, rng: Seed = None,
                       confidence: float = 0.999, max_iterations: int = 2000) -> EssentialEstimate:
    """E_b_a from n >= 8 ray correspondences by the linear 8-point algorithm
    on conditioned rays, projected to singular values (1, 1, 0).

    With ``ransac_threshold`` (radians, :func:`essential_errors`) it is
    RANSAC over 8-point samples, seeded by ``rng``, refitted on the inliers.
    Raises ValueError for degenerate input.
    """
    a, b = ray_pairs(rays_a, rays_b, 8, "an essential matrix")
    return EssentialEstimate(*fit_pairs(a, b, 8, _eight_point, essential_errors, ransac_threshold, rng, confidence,
                                        max_iterations))


def pose_candidates(E_b_a: Any) -> List[Tuple[np.ndarray, np.ndarray]]:
    """The four (R_b_a, unit t_b_a) with [t]x R proportional to E."""
    U, _, Vt = np.linalg.svd(np.asarray(E_b_a, dtype=np.float64))
    if np.linalg.det(U) < 0:
        U = -U
    if np.linalg.det(Vt) < 0:
        Vt = -Vt
    W = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    t = U[:, 2]
    return [(U @ W @ Vt, t), (U @ W @ Vt, -t), (U @ W.T @ Vt, t), (U @ W.T @ Vt, -t)]


def relative_pose(rays_a: Any, rays_b: Any, ransac_threshold: Optional[float] = None, rng: Seed = None,
                  confidence: float = 0.999, max_iterations: int = 2000) -> RelativePose:
    """R_b_a and the unit t_b_a from ray correspondences: the essential
    matrix (:func:`estimate_essential`), then of its four decompositions the
    one with the most points at positive depth along both rays (cheirality
    on the rays, valid beyond 90 deg). Raises ValueError when no
    decomposition puts any point in front of both cameras."""
    a, b = ray_pairs(rays_a, rays_b, 8, "a relative pose")
    est = estimate_essential(a, b, ransac_threshold, rng, confidence, max_iterations)
    best = None
    for R, t in pose_candidates(est.E_b_a):
        lam_a, lam_b, ok = ray_depths(a, b, R, t)
        front = est.inliers & ok & (lam_a > 0) & (lam_b > 0)
        if best is None or front.sum() > best[2].sum():
            best = (R, t, front)
    R, t, front = best
    if not front.any():
        raise ValueError("no decomposition of the essential matrix puts any point in front of both cameras")
    return RelativePose(R, t, est.E_b_a, front)
