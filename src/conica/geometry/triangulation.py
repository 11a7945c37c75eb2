"""Triangulation of ray pairs, and the reprojection error of the result.

Camera a is the reference: a point X_a maps into camera b as
X_b = R_b_a X_a + t_b_a. Camera b's centre in frame a is c = -R_b_a^T t_b_a
and its ray x_b has direction R_b_a^T x_b there.

- midpoint: the middle of the shortest segment between the two rays.
- optimal: the point minimising the sum of squared angular errors
  sin^2(angle(X_a, x_a)) + sin^2(angle(X_b, x_b)), by damped Gauss-Newton from
  the midpoint. Angular, so it treats rays beyond 90 deg like any other.

A point is valid when the rays are not parallel (parallax above
``MIN_PARALLAX`` radians) and it lies at positive depth along both rays.
Invalid points are NaN, with ``valid`` False, as for ``camera.project``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Tuple

import numpy as np

from ..models import CameraModel
from ._checks import ray_pairs, rotation, vector3
from .lifting import angle_between

__all__ = ["MIN_PARALLAX", "Triangulation", "ray_depths", "triangulate_midpoint", "triangulate_optimal",
           "reprojection_errors", "angular_errors"]

#: Rays closer than this to parallel (radians) give no depth: below it the
#: intersection moves by more than the baseline for an angular change of
#: 1e-9 rad, so double precision no longer determines it.
MIN_PARALLAX = 1e-9

#: Gauss-Newton stops when every point's step is below this fraction of its
#: distance from camera a (the result is then exact to double precision).
_STEP_TOLERANCE = 1e-13
_MAX_ITERATIONS = 50


@dataclass(frozen=True)
class Triangulation:
    X_a: np.ndarray  #: (n, 3) points in camera a's frame; NaN where not valid
    valid: np.ndarray  #: (n,) bool


def ray_depths(rays_a: np.ndarray, rays_b: np.ndarray, R_b_a: np.ndarray,
               t_b_a: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Distances lambda_a, lambda_b along unit rays to the closest points of
    the two rays, and where the rays are not parallel (``MIN_PARALLAX``)."""
    d_b = rays_b @ R_b_a  # R^T x_b per row
    c = -R_b_a.T @ t_b_a
    cos = np.einsum("ni,ni->n", rays_a, d_b)
    sin2 = np.sum(np.cross(rays_a, d_b) ** 2, axis=1)
    ok = sin2 > MIN_PARALLAX ** 2
    denom = np.where(ok, sin2, 1.0)
    pa, pb = rays_a @ c, d_b @ c
    lam_a = (pa - cos * pb) / denom
    lam_b = (cos * pa - pb) / denom
    return lam_a, lam_b, ok


def _finish(X: np.ndarray, valid: np.ndarray) -> Triangulation:
    if not valid.any():
        raise ValueError(f"none of the {len(valid)} ray pairs triangulates: the rays are parallel or meet behind "
                         "a camera (check R_b_a, t_b_a and the correspondences)")
    X = X.copy()
    X[~valid] = np.nan
    return Triangulation(X, valid)


def _inputs(rays_a: Any, rays_b: Any, R_b_a: Any, t_b_a: Any):
    a, b = ray_pairs(rays_a, rays_b, 1, "triangulation")
    R, t = rotation(R_b_a, "R_b_a"), vector3(t_b_a, "t_b_a")
    if not np.linalg.norm(t) > 0:
        raise ValueError("t_b_a is zero: without a baseline the rays do not triangulate")
    return a, b, R, t


def triangulate_midpoint(rays_a: Any, rays_b: Any, R_b_a: Any, t_b_a: Any) -> Triangulation:
    """The midpoints of the shortest segments between the ray pairs."""
    a, b, R, t = _inputs(rays_a, rays_b, R_b_a, t_b_a)
    lam_a, lam_b, ok = ray_depths(a, b, R, t)
    X = 0.5 * (lam_a[:, None] * a + (-R.T @ t) + lam_b[:, None] * (b @ R))
    return _finish(X, ok & (lam_a > 0) & (lam_b > 0))


def _tangent_basis(rays: np.ndarray) -> np.ndarray:
    """(n, 2, 3): two unit rows orthogonal to each ray and to each other."""
    helper = np.where(np.abs(rays[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    e1 = np.cross(rays, helper)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    return np.stack([e1, np.cross(rays, e1)], axis=1)


def _residuals(X: np.ndarray, Pa: np.ndarray, Pb: np.ndarray, R: np.ndarray, t: np.ndarray):
    """Residuals (n, 4): the tangent components of the unit directions of X
    in each camera (sines of the angular errors), and their Jacobian (n, 4, 3)."""
    Y = X @ R.T + t
    out, jac = [], []
    for P, V, dV_dX in ((Pa, X, np.eye(3)), (Pb, Y, R)):
        norm = np.linalg.norm(V, axis=1)
        u = V / norm[:, None]
        out.append(np.einsum("nki,ni->nk", P, u))
        d_u = (np.eye(3) - u[:, :, None] * u[:, None, :]) / norm[:, None, None]
        jac.append(P @ d_u @ dV_dX)
    return np.concatenate(out, axis=1), np.concatenate(jac, axis=1)


def triangulate_optimal(rays_a: Any, rays_b: Any, R_b_a: Any, t_b_a: Any) -> Triangulation:
    """The points minimising the sum of squared sines of the angular errors
    in both cameras, by Levenberg-Marquardt from the midpoint, per point."""
    a, b, R, t = _inputs(rays_a, rays_b, R_b_a, t_b_a)
    start = triangulate_midpoint(a, b, R, t)
    valid = start.valid.copy()
    X = start.X_a[valid]
    Pa, Pb = _tangent_basis(a[valid]), _tangent_basis(b[valid])
    damping = np.full(len(X), 1e-6)
    r, J = _residuals(X, Pa, Pb, R, t)
    cost = np.einsum("nk,nk->n", r, r)
    active = np.ones(len(X), dtype=bool)
    for _ in range(_MAX_ITERATIONS):
        if not active.any():
            break
        JtJ = np.einsum("nki,nkj->nij", J, J)
        g = np.einsum("nki,nk->ni", J, r)
        A = JtJ + damping[:, None, None] * (np.diagonal(JtJ, axis1=1, axis2=2)[:, :, None] * np.eye(3))  # Marquardt
        step = -np.linalg.solve(A, g[:, :, None])[:, :, 0]
        step[~active] = 0.0
        X_new = X + step
        r_new, J_new = _residuals(X_new, Pa, Pb, R, t)
        cost_new = np.einsum("nk,nk->n", r_new, r_new)
        better = active & (cost_new <= cost)
        X[better], r[better], J[better], cost[better] = X_new[better], r_new[better], J_new[better], cost_new[better]
        damping = np.where(better, damping * 0.1, damping * 10.0)
        small = np.linalg.norm(step, axis=1) <= _STEP_TOLERANCE * np.linalg.norm(X, axis=1)
        active &= ~(small | (damping > 1e12))
    out = np.full((len(a), 3), np.nan)
    out[valid] = X
    Y = X @ R.T + t
    in_front = (np.einsum("ni,ni->n", X, a[valid]) > 0) & (np.einsum("ni,ni->n", Y, b[valid]) > 0)
    valid[valid] = in_front
    return _finish(out, valid)


def angular_errors(X_a: Any, rays_a: Any, rays_b: Any, R_b_a: Any, t_b_a: Any) -> Tuple[np.ndarray, np.ndarray]:
    """Angles (radians) between each point's direction and its ray, in
    camera a and in camera b."""
    a, b, R, t = _inputs(rays_a, rays_b, R_b_a, t_b_a)
    X = np.asarray(X_a, dtype=np.float64)
    return angle_between(X, a), angle_between(X @ R.T + t, b)


def reprojection_errors(camera_a: CameraModel, uv_a: Any, camera_b: CameraModel, uv_b: Any, X_a: Any,
                        R_b_a: Any, t_b_a: Any) -> Tuple[np.ndarray, np.ndarray]:
    """Pixel distances between the observations and the projections of the
    points ``X_a`` into camera a and (as R_b_a X_a + t_b_a) camera b. NaN
    where a point does not project validly."""
    X = np.asarray(X_a, dtype=np.float64)
    R, t = rotation(R_b_a, "R_b_a"), vector3(t_b_a, "t_b_a")
    pa, _ = camera_a.project(X)
    pb, _ = camera_b.project(X @ R.T + t)
    return (np.linalg.norm(pa - np.asarray(uv_a, dtype=np.float64), axis=-1),
            np.linalg.norm(pb - np.asarray(uv_b, dtype=np.float64), axis=-1))
