"""Field of view of a camera: what its model can see and what its image shows.

For the ray-angle limit of EUCM in closed form see
:func:`conica.eucm.max_ray_angle`; :func:`max_ray_angle` here works for every
model from its validity predicate alone, which is also how the two are tested
against each other.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Optional

import numpy as np

from .models import CameraModel

__all__ = ["max_ray_angle", "FieldOfView", "field_of_view"]


def _directions(theta: np.ndarray, phi: np.ndarray) -> np.ndarray:
    theta, phi = np.broadcast_arrays(theta, phi)
    st = np.sin(theta)
    return np.stack([st * np.cos(phi), st * np.sin(phi), np.cos(theta)], axis=-1)


def max_ray_angle(camera: CameraModel, azimuths: int = 16) -> float:
    """The largest angle (radians) from the optical axis up to which every ray
    projects validly, the smallest over ``azimuths`` directions around the
    axis. Found by a dense scan of the validity predicate, then bisection to
    about 1e-12 rad; pi where every ray but the one straight back projects."""
    phi = np.linspace(0, 2 * np.pi, azimuths, endpoint=False)
    theta = np.linspace(0, np.pi, 4097)
    _, valid = camera.project(_directions(theta[None, :], phi[:, None]))
    if not valid[:, 0].all():
        return 0.0
    first_bad = np.where(valid.all(axis=1), theta.size, np.argmin(valid, axis=1))
    lo = theta[first_bad - 1]
    hi = np.where(first_bad < theta.size, theta[np.minimum(first_bad, theta.size - 1)], np.pi)
    for _ in range(45):
        mid = 0.5 * (lo + hi)
        _, ok = camera.project(_directions(mid, phi))
        lo = np.where(ok, mid, lo)
        hi = np.where(ok, hi, mid)
    return float(lo.min())


@dataclass(frozen=True)
class FieldOfView:
    """Ray angles in degrees from the optical axis. ``border`` and ``corners``
    map a place in the image (``left``, ``top_left``, ...) to the angle of the
    ray through the outer edge of that pixel, or None where the pixel is
    outside what the model can unproject (outside a fisheye's image circle).
    The spans add the angles on either side of the principal point, so they
    may exceed 180 deg."""

    max_ray_angle_deg: float
    border: Dict[str, Optional[float]]
    corners: Dict[str, Optional[float]]
    horizontal_deg: Optional[float] = None
    vertical_deg: Optional[float] = None
    diagonal_deg: Optional[float] = None


def field_of_view(camera: CameraModel) -> FieldOfView:
    """Field of view of a camera with a size: the model's limit and the angles
    at the image border and corners (pixel centres at integers, so the image
    spans -0.5 .. width - 0.5)."""
    if camera.size is None:
        raise ValueError("field_of_view needs a camera with a size")
    w, h = camera.size
    x0, x1, y0, y1 = -0.5, w - 0.5, -0.5, h - 0.5
    xc, yc = (w - 1) / 2, (h - 1) / 2
    places = {
        "left": (x0, yc), "right": (x1, yc), "top": (xc, y0), "bottom": (xc, y1),
        "top_left": (x0, y0), "top_right": (x1, y0), "bottom_left": (x0, y1), "bottom_right": (x1, y1),
    }
    rays, valid = camera.unproject(np.array(list(places.values())))
    ray_of = {k: (rays[i] if valid[i] else None) for i, k in enumerate(places)}

    def angle_deg(v):
        return None if v is None else float(np.degrees(np.arccos(np.clip(v[2], -1, 1))))

    angles = {k: angle_deg(v) for k, v in ray_of.items()}
    def span(a, b):
        if angles[a] is None or angles[b] is None:
            return None
        return angles[a] + angles[b]

    return FieldOfView(
        max_ray_angle_deg=float(np.degrees(max_ray_angle(camera))),
        border={k: angles[k] for k in ("left", "right", "top", "bottom")},
        corners={k: angles[k] for k in ("top_left", "top_right", "bottom_left", "bottom_right")},
        horizontal_deg=span("left", "right"),
        vertical_deg=span("top", "bottom"),
        diagonal_deg=span("top_left", "bottom_right"),
    )
