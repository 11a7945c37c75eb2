"""How far an estimated camera is from the true one, in pixels.

Residuals only say how well a model fits its own data; against a known true
camera (a synthetic dataset) the honest measure is the projection error:
take rays spread over the field of view, project each through the true and
the estimated camera, and measure the pixel distance. A calibration cannot
tell a small rotation of the camera from a matching change of its poses
(for example, most of a principal-point error is absorbed by rotating every
board pose a little), so the estimated camera is first turned by the
rotation that best aligns it with the true one, and only what no rotation
explains counts as error.

The rotation is found by Gauss-Newton on a rotation vector: with
X = R d, a small turn exp([w]x) R changes the estimated pixel by
d_uv_d_X (-[X]x) w, the models' analytic d_uv_d_X (eq. 50 for EUCM) giving
the Jacobian; it starts from the identity and converges in a few steps.
"""

from __future__ import annotations

from typing import Optional, Tuple

import numpy as np

from .models import CameraModel
from .transforms import rotation_from_rotvec, skew

__all__ = ["align_rotation", "pixel_grid", "projection_error", "projection_errors"]

_MAX_STEPS = 20
_STEP_TOLERANCE = 1e-12  # radians: a Gauss-Newton step this small has converged


def pixel_grid(camera: CameraModel, n: int) -> np.ndarray:
    """About ``n`` pixel centres on a regular grid over the whole image,
    corners included, as an ``(m, 2)`` array."""
    if camera.size is None:
        raise ValueError("pixel_grid needs a camera with a size")
    if n < 4:
        raise ValueError(f"n must be >= 4, got {n}")
    w, h = camera.size
    nu = max(2, int(round(np.sqrt(n * w / h))))
    nv = max(2, int(round(n / nu)))
    u, v = np.meshgrid(np.linspace(0, w - 1, nu), np.linspace(0, h - 1, nv))
    return np.stack([u.ravel(), v.ravel()], axis=1)


def align_rotation(rays: np.ndarray, uv_target: np.ndarray, camera: CameraModel) -> np.ndarray:
    """The rotation R (3 x 3) that minimises the summed squared distance
    between ``camera.project(R @ ray)`` and ``uv_target`` over the rows of
    ``rays`` ``(m, 3)`` and ``uv_target`` ``(m, 2)``, by Gauss-Newton (see
    the module docstring). Rays that do not project validly are left out."""
    R = np.eye(3)
    for _ in range(_MAX_STEPS):
        X = rays @ R.T
        uv, valid, d_uv_d_X, _ = camera.project(X, jacobians=True)
        if valid.sum() < 2:
            raise ValueError("align_rotation: fewer than 2 rays project through the camera")
        J = (d_uv_d_X[valid] @ -skew(X[valid])).reshape(-1, 3)  # d uv / d w, stacked (2 m, 3)
        r = (uv[valid] - uv_target[valid]).reshape(-1)
        step = np.linalg.lstsq(J, -r, rcond=None)[0]
        R = rotation_from_rotvec(step) @ R
        if np.linalg.norm(step) < _STEP_TOLERANCE:
            break
    return R


def projection_errors(true_cam: CameraModel, est_cam: CameraModel, max_angle: Optional[float] = None,
                      n: int = 4000, align: bool = True) -> Tuple[np.ndarray, np.ndarray]:
    """The per-ray pixel distances behind :func:`projection_error`, and the
    pixels of ``true_cam`` they belong to: ``(errors (m,), uv (m, 2))``.
    Rays that ``est_cam`` cannot project have an infinite error."""
    uv = pixel_grid(true_cam, n)
    rays, valid = true_cam.unproject(uv)
    if max_angle is not None:
        with np.errstate(invalid="ignore"):
            valid &= rays[:, 2] >= np.cos(max_angle)
    rays, uv = rays[valid], uv[valid]
    if len(rays) < 2:
        raise ValueError("projection_error: no rays of the true camera within the field of view")
    R = align_rotation(rays, uv, est_cam) if align else np.eye(3)
    uv_est, ok = est_cam.project(rays @ R.T)
    errors = np.where(ok, np.linalg.norm(uv_est - uv, axis=1), np.inf)
    return errors, uv


def projection_error(true_cam: CameraModel, est_cam: CameraModel, max_angle: Optional[float] = None,
                     n: int = 4000, align: bool = True) -> Tuple[float, float]:
    """``(rms_px, max_px)``: how far ``est_cam`` projects rays from where
    ``true_cam`` does, after the best rotation between the two camera frames.

    The rays are those of about ``n`` pixels of ``true_cam`` on a regular
    grid over its image (:func:`pixel_grid`) that unproject validly, and
    whose angle from the optical axis is at most ``max_angle`` (radians)
    where given: pass the covered field of view, since a calibration says
    nothing about rays it never saw. With ``align=False`` no rotation is
    applied. Rays that ``est_cam`` cannot project count as infinitely far.

    Example
    -------
    >>> import conica
    >>> from conica.accuracy import projection_error
    >>> cam = conica.EUCM(fu=300, fv=300, u0=640, v0=480, alpha=0.6, beta=1.0, size=(1280, 960))
    >>> [round(e, 9) for e in projection_error(cam, cam)]
    [0.0, 0.0]
    """
    errors, _ = projection_errors(true_cam, est_cam, max_angle, n, align)
    return float(np.sqrt(np.mean(errors ** 2))), float(errors.max())
