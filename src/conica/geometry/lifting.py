"""Pixels to rays and to the EUCM projection surface, and the conditioning
transform of the linear solvers.

Every estimator here works on bearing vectors (unit rays), which point the
way the camera looked, even beyond 90 deg from the optical axis where a
pinhole-normalised point (x/z, y/z) flips or does not exist.
"""

from __future__ import annotations

from typing import Any, Tuple

import numpy as np

from ..models import CameraModel

__all__ = ["lift_pairs", "lift_to_surface"]

#: Rays whose second-moment matrix has a smallest eigenvalue below this
#: fraction of the largest lie in one plane through the centre (to double
#: precision): the points are collinear or coincide, and no homography or
#: essential matrix is determined by them.
_COPLANAR_RATIO = 1e-12


def lift_pairs(camera_a: CameraModel, uv_a: Any, camera_b: CameraModel,
               uv_b: Any) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit rays of corresponding pixels in two cameras.

    Returns ``(rays_a, rays_b, valid)`` where ``valid`` marks the pairs whose
    pixels both unproject; the rays are of those pairs only. Raises
    ValueError when the pixel arrays differ in length or no pair is valid.
    """
    ra, va = camera_a.unproject(uv_a)
    rb, vb = camera_b.unproject(uv_b)
    if ra.ndim != 2 or ra.shape != rb.shape:
        raise ValueError(f"uv_a and uv_b must both have shape (n, 2), got {np.shape(uv_a)} and {np.shape(uv_b)}")
    valid = va & vb
    if not valid.any():
        raise ValueError(f"none of the {len(valid)} correspondences has a valid ray in both cameras "
                         "(pixels outside what the models can unproject)")
    return ra[valid], rb[valid], valid


def lift_to_surface(camera: CameraModel, uv: Any) -> Tuple[np.ndarray, np.ndarray]:
    """Points X_p on EUCM's projection surface eta(X) = 1 for pixels ``uv``
    (eq. 42): X_p = (x_m, y_m, z(x_m, y_m)) with m = K^-1 p on the normalised
    plane and z of eq. 37. Computed as ray / eta(ray) (eq. 41), the same point.
    X_p and the unit ray differ by the positive factor eta, so every
    estimator here gives the same result on either.
    """
    if camera.model != "eucm":
        raise ValueError(f"the projection surface of eq. 42 is EUCM's; this camera is {camera.model} "
                         "(use camera.unproject for rays)")
    rays, valid = camera.unproject(uv)
    _, _, _, _, alpha, beta = camera.params
    rho = np.sqrt(beta * (rays[..., 0] ** 2 + rays[..., 1] ** 2) + rays[..., 2] ** 2)
    eta = alpha * rho + (1.0 - alpha) * rays[..., 2]  # eq. 20
    return rays / eta[..., None], valid


def conditioning(rays: np.ndarray, name: str) -> np.ndarray:
    """The linear map T with (T x) of second moment proportional to the
    identity: Hartley's normalisation for rays in any direction. It is a
    linear change of the homogeneous coordinates, so it keeps each ray's
    sense (no division by z). Raises ValueError for coplanar rays."""
    moment = rays.T @ rays / len(rays)
    w, V = np.linalg.eigh(moment)
    if not w[0] > _COPLANAR_RATIO * w[2]:
        raise ValueError(f"{name}: the rays lie in one plane through the camera centre "
                         "(collinear or identical points): the geometry is not determined")
    return (V / np.sqrt(w)) @ V.T


def conditioned(rays: np.ndarray, T: np.ndarray) -> np.ndarray:
    """T x for each ray, rescaled to unit length (a positive factor)."""
    y = rays @ T.T
    return y / np.linalg.norm(y, axis=1, keepdims=True)


def angle_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angle (radians, in [0, pi]) between rows of a and b, accurate near 0."""
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.einsum("...i,...i->...", a, b))
