"""The homography between two calibrated cameras that see a plane (paper
section III-D, eq. 40-47), estimated on rays and decomposed into motion and
plane.

For a plane n_a . X_a = d_a (eq. 40) and the motion X_b = R_b_a X_a + t_b_a
(eq. 44), the points of the projection surfaces (eq. 41-42), or equally the
unit rays, satisfy lambda x_b = H_b_a x_a with lambda > 0 (eq. 45-47) and

    H_b_a = R_b_a + t_b_a n_a^T / d_a.                                   (eq. 46)

Everything is done on the rays themselves, never on x / z: a ray beyond 90
deg from the axis keeps its direction, and the sign of lambda is used (a
correspondence mapped to the opposite ray is an outlier).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, List, Optional

import numpy as np

from ..transforms import skew
from ._checks import ray_pairs, unit_rays
from .lifting import angle_between, conditioned, conditioning
from .ransac import Seed, fit_pairs

__all__ = ["HomographyEstimate", "PlanarMotion", "estimate_homography", "homography_errors", "decompose_homography"]

#: The DLT's second-smallest singular value below this fraction of the
#: largest means a null space of dimension > 1 (to double precision): three
#: of four points collinear, or fewer than four distinct points.
_RANK_RATIO = 1e-9
#: Singular values of a normalised homography within this of each other are
#: equal: the motion is a pure rotation and the plane is not observable.
_PURE_ROTATION = 1e-12


@dataclass(frozen=True)
class HomographyEstimate:
    H_b_a: np.ndarray  #: 3 x 3, with x_b ~ H_b_a x_a at a positive scale; middle singular value 1
    inliers: np.ndarray  #: (n,) bool; all True without RANSAC


@dataclass(frozen=True)
class PlanarMotion:
    """One decomposition H_b_a = R_b_a + t_over_d n_a^T (eq. 46)."""

    R_b_a: np.ndarray  #: rotation from camera a to camera b
    t_over_d: np.ndarray  #: t_b_a / d_a
    #: unit plane normal in camera a, pointing from a to the plane; None for a pure rotation
    normal_a: Optional[np.ndarray]
    points_in_front: int  #: correspondences in front of the plane seen by both cameras


def _dlt(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """H with b ~ H a by the DLT on conditioned rays: rows [b]x (I kron a^T)."""
    Ta, Tb = conditioning(a, "rays_a"), conditioning(b, "rays_b")
    ca, cb = conditioned(a, Ta), conditioned(b, Tb)
    n = len(a)
    kron = np.zeros((n, 3, 9))
    for i in range(3):
        kron[:, i, 3 * i:3 * i + 3] = ca
    A = (skew(cb) @ kron).reshape(3 * n, 9)
    _, s, Vt = np.linalg.svd(A, full_matrices=True)
    if len(s) < 8 or not s[7] > _RANK_RATIO * s[0]:
        raise ValueError("the correspondences do not determine a homography "
                         "(fewer than four distinct points, or three of four collinear)")
    H = np.linalg.solve(Tb, Vt[-1].reshape(3, 3)) @ Ta
    s = np.linalg.svd(H, compute_uv=False)
    if not s[2] > _RANK_RATIO * s[0]:
        raise ValueError("the correspondences give a singular homography (three points collinear in one view only)")
    if np.sum(np.sign(np.einsum("ij,nj,ni->n", H, a, b))) < 0:  # eq. 47 with lambda > 0
        H = -H
    return H / s[1]


def homography_errors(H_b_a: Any, rays_a: Any, rays_b: Any) -> np.ndarray:
    """Per correspondence, the larger of the angles (radians) between H x_a
    and x_b and between H^-1 x_b and x_a; pi for a ray mapped backwards."""
    H = np.asarray(H_b_a, dtype=np.float64)
    a, b = unit_rays(rays_a, "rays_a"), unit_rays(rays_b, "rays_b")
    forward = angle_between(a @ H.T, b)
    backward = angle_between(np.linalg.solve(H, b.T).T, a)
    return np.maximum(forward, backward)


def estimate_homography(rays_a: Any, rays_b: Any, ransac_threshold: Optional[float] = None, rng: Seed = None,
                        confidence: float = 0.999, max_iterations: int = 2000) -> HomographyEstimate:
    """H_b_a from n >= 4 ray correspondences (eq. 47) by the normalised DLT.

    ``rays_a``, ``rays_b``: ``(n, 3)`` directions in each camera (e.g. from
    ``camera.unproject`` or :func:`conica.geometry.lift_to_surface`; any
    positive scale). With ``ransac_threshold`` (radians, the angular error of
    :func:`homography_errors`) the estimate is RANSAC over 4-point samples,
    seeded by ``rng``, then refitted on the inliers. Raises ValueError for
    degenerate input (collinear or identical points, too few pairs).
    """
    a, b = ray_pairs(rays_a, rays_b, 4, "a homography")
    return HomographyEstimate(*fit_pairs(a, b, 4, _dlt, homography_errors, ransac_threshold, rng, confidence,
                                         max_iterations))


def _candidates(H: np.ndarray):
    """The four (R, T, N) with H = R + T N^T for H normalised to a middle
    singular value of 1, from the eigenvectors of H^T H (Ma, Soatto, Kosecka,
    Sastry, An Invitation to 3-D Vision, 2004, sec. 5.3.3)."""
    _, s, Vt = np.linalg.svd(H)
    s1, s3 = s[0] ** 2, s[2] ** 2
    v1, v2, v3 = Vt
    if s1 - s3 < _PURE_ROTATION:
        return []
    a, c = np.sqrt(max(1.0 - s3, 0.0)), np.sqrt(max(s1 - 1.0, 0.0))
    out = []
    for u in ((a * v1 + c * v3) / np.sqrt(s1 - s3), (a * v1 - c * v3) / np.sqrt(s1 - s3)):
        U = np.column_stack([v2, u, np.cross(v2, u)])
        Hv2, Hu = H @ v2, H @ u
        W = np.column_stack([Hv2, Hu, np.cross(Hv2, Hu)])
        R = W @ U.T
        N = np.cross(v2, u)
        T = (H - R) @ N
        out += [(R, T, N), (R, -T, -N)]
    return out


def decompose_homography(H_b_a: Any, rays_a: Any, rays_b: Any) -> List[PlanarMotion]:
    """The motions and planes of H_b_a (eq. 46) in which the plane is in
    front of both cameras for the most correspondences.

    Of the four algebraic solutions, those whose normal n_a has n_a . x_a > 0
    (the plane is in front of camera a along each ray, d_a > 0) and
    (R n_a) . x_b > 0 (likewise for camera b) are kept; generically two
    remain, and a known normal or a third view decides. Rays in any direction
    work (the test uses no z). ``H_b_a`` must have x_b ~ H x_a at a positive
    scale, as :func:`estimate_homography` returns it. A pure rotation gives
    one solution with t_over_d = 0 and no normal.
    """
    H = np.asarray(H_b_a, dtype=np.float64)
    if H.shape != (3, 3) or not np.isfinite(H).all():
        raise ValueError(f"H_b_a must be a finite 3 x 3 matrix, got shape {H.shape}")
    s = np.linalg.svd(H, compute_uv=False)
    if not s[2] > 0:
        raise ValueError("H_b_a is singular: not a homography between two views of a plane")
    H = H / s[1]
    a, b = ray_pairs(rays_a, rays_b, 1, "decompose_homography")
    candidates = _candidates(H)
    if not candidates:
        return [PlanarMotion(H.copy(), np.zeros(3), None, len(a))]
    scored = []
    for R, T, N in candidates:
        front = (a @ N > 0) & (b @ (R @ N) > 0)
        scored.append(PlanarMotion(R, T, N, int(front.sum())))
    best = max(m.points_in_front for m in scored)
    return [m for m in scored if m.points_in_front == best]
