"""The epipolar curve: where the ray of a pixel of camera a can appear in
camera b.

The points X_a = lambda x_a (lambda > 0) seen by the pixel are, in camera b,
X_b = lambda R_b_a x_a + t_b_a: directions on the arc of the epipolar plane
from t_b_a (lambda -> 0, the epipole: camera a's centre) to R_b_a x_a
(lambda -> infinity, the vanishing point). Sampling that arc and projecting
it with camera b's model draws the curve; under EUCM (as under UCM) the
image of a plane through the centre is a conic, so the curve is an arc of a
conic, and with ``full=True`` the whole great circle of the plane is drawn.
"""

from __future__ import annotations

from typing import Any, Tuple

import numpy as np

from ..models import CameraModel
from ._checks import rotation, vector3

__all__ = ["epipolar_curve"]

#: A pixel's ray closer than this (radians) to the baseline has no epipolar
#: plane: its curve is the single epipole.
_MIN_ANGLE_TO_BASELINE = 1e-9


def epipolar_curve(camera_a: CameraModel, uv_a: Any, camera_b: CameraModel, R_b_a: Any, t_b_a: Any,
                   samples: int = 256, full: bool = False) -> Tuple[np.ndarray, np.ndarray]:
    """Pixels of camera b along the epipolar curve of pixel ``uv_a`` (2,).

    Returns ``(uv_b, valid)`` of shapes ``(samples, 2)`` and ``(samples,)``,
    from the epipole toward the vanishing point of the ray, at equal angular
    steps; with ``full`` the whole epipolar great circle (including the
    directions behind camera a). ``valid`` is camera b's projection validity;
    invalid samples are NaN. Raises ValueError if the pixel has no ray, or
    its ray lies along the baseline.
    """
    R, t = rotation(R_b_a, "R_b_a"), vector3(t_b_a, "t_b_a")
    if not np.linalg.norm(t) > 0:
        raise ValueError("t_b_a is zero: without a baseline there is no epipolar geometry")
    if int(samples) != samples or samples < 2:
        raise ValueError(f"samples must be a whole number >= 2, got {samples}")
    pixel = np.asarray(uv_a, dtype=np.float64)
    if pixel.shape != (2,):
        raise ValueError(f"uv_a must be one pixel, shape (2,), got {pixel.shape}")
    ray, ok = camera_a.unproject(pixel)
    if not ok:
        raise ValueError(f"pixel {pixel.tolist()} of camera a has no ray (outside what its model unprojects)")
    e = t / np.linalg.norm(t)
    d = R @ ray
    w = d - (d @ e) * e
    if not np.linalg.norm(w) > np.sin(_MIN_ANGLE_TO_BASELINE):
        raise ValueError("the pixel's ray lies along the baseline: its epipolar curve is the single epipole")
    w /= np.linalg.norm(w)
    end = 2.0 * np.pi if full else np.arctan2(d @ w, d @ e)
    theta = np.linspace(0.0, end, int(samples), endpoint=not full)
    directions = np.cos(theta)[:, None] * e + np.sin(theta)[:, None] * w
    return camera_b.project(directions)
