"""EUCM's projection surface and what follows from it (paper section III).

The projection curve eta_hat(r, z) = 1 is the conic of eq. 25 through
(r, z) = (0, 1): a hyperbola for alpha < 0.5, a parabola at 0.5 (eq. 26), an
ellipse above. Computed by the C++ core (``conica/analysis/eucm_surface.hpp``).
"""

from __future__ import annotations

from typing import Tuple

import numpy as np

from . import _core
from .models import MODELS

__all__ = ["conic_type", "max_ray_angle", "max_unproject_radius", "projection_curve", "from_ucm"]


def conic_type(alpha: float) -> str:
    """``"hyperbola"``, ``"parabola"`` or ``"ellipse"`` (eq. 25-26)."""
    return _core.eucm_conic_type(float(alpha))


def max_ray_angle(alpha: float, beta: float) -> float:
    """Largest angle (radians) from the optical axis of a ray that projects validly."""
    return _core.eucm_max_ray_angle(float(alpha), float(beta))


def max_unproject_radius(alpha: float, beta: float) -> float:
    """Largest radius on the normalised plane that unprojects (eq. 39); inf for alpha <= 0.5."""
    return _core.eucm_max_unproject_radius(float(alpha), float(beta))


def projection_curve(alpha: float, beta: float, theta) -> Tuple[np.ndarray, np.ndarray]:
    """Points ``(r, z)`` of the projection curve on rays at angles ``theta``
    (radians) from the optical axis; NaN where a ray does not project. For
    figures like the paper's Fig. 2 and 6."""
    theta = np.asarray(theta, dtype=np.float64)
    rz = np.empty((theta.size, 2))
    _core.eucm_projection_curve(float(alpha), float(beta), np.ascontiguousarray(theta.ravel()), rz)
    return rz[:, 0].reshape(theta.shape), rz[:, 1].reshape(theta.shape)


def from_ucm(ucm):
    """The EUCM camera equal to a UCM camera: beta = 1, alpha = xi / (1 + xi),
    f = f_ucm / (1 + xi), same principal point (exact)."""
    return MODELS["eucm"].from_params(_core.eucm_from_ucm(np.asarray(ucm.params)), size=ucm.size)
