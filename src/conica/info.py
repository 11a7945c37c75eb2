"""``conica info``: what a camera file describes, in words a user checks."""

from __future__ import annotations

import math
from typing import List

from . import eucm
from .fov import field_of_view
from .models import CameraModel

__all__ = ["describe"]


def _deg(x) -> str:
    return "outside the image circle" if x is None else f"{x:.2f} deg"


def describe(camera: CameraModel) -> str:
    """A multi-line description: model, parameters, field of view and, for
    EUCM, the projection surface."""
    lines: List[str] = [f"model       {camera.model} ({type(camera).__name__})"]
    if camera.size:
        lines.append(f"image size  {camera.size[0]} x {camera.size[1]} px")
    lines.append("parameters")
    for name, value in camera.params_dict().items():
        lines.append(f"  {name:<6} {value:.10g}")
    fov = field_of_view(camera)
    lines.append("field of view (ray angle from the optical axis)")
    lines.append(f"  largest valid ray angle  {fov.max_ray_angle_deg:.2f} deg "
                 f"(a cone of {2 * fov.max_ray_angle_deg:.2f} deg)")
    for k, v in fov.border.items():
        lines.append(f"  border {k:<13} {_deg(v)}")
    for k, v in fov.corners.items():
        lines.append(f"  corner {k:<13} {_deg(v)}")
    for k, v in (("horizontal", fov.horizontal_deg), ("vertical", fov.vertical_deg), ("diagonal", fov.diagonal_deg)):
        lines.append(f"  {k:<20} {'n/a (edge outside the image circle)' if v is None else f'{v:.2f} deg'}")
    if camera.model == "eucm":
        alpha, beta = camera.params[4], camera.params[5]
        r = eucm.max_unproject_radius(alpha, beta)
        lines.append("projection surface (paper III-A to III-C)")
        lines.append(f"  conic type               {eucm.conic_type(alpha)} (alpha = {alpha:.6g})")
        if math.isinf(r):
            lines.append("  unprojection radius      unbounded (alpha <= 0.5, eq. 38 always holds)")
        else:
            fu, fv = camera.params[0], camera.params[1]
            lines.append(f"  unprojection radius      {r:.6g} on the normalised plane "
                         f"({r * fu:.1f} px along u, {r * fv:.1f} px along v; eq. 39)")
    return "\n".join(lines)
