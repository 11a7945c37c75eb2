"""A lens to render through: a camera model plus the image circle it lights.

A camera model says where a ray lands; a real fisheye lens also has a field
stop, so rays beyond some angle from the optical axis never reach the sensor
and the image is black outside a circle. :class:`Lens` carries that angle
(``half_fov``, radians). Where it is None the lens lights every ray its model
can unproject.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from ..camera_file import load
from ..fov import max_ray_angle
from ..models import CameraModel

__all__ = ["Lens", "lens_from_camera_file"]


@dataclass(frozen=True)
class Lens:
    name: str  #: a preset name or the camera file it came from
    camera: CameraModel  #: the true model, with its image size
    half_fov: Optional[float] = None  #: the image circle's half-angle, radians; None: the model's own limit

    def __post_init__(self) -> None:
        if self.camera.size is None:
            raise ValueError(f"lens {self.name!r}: the camera needs an image size")
        if self.half_fov is not None and not 0 < self.half_fov <= np.pi:
            raise ValueError(f"lens {self.name!r}: half_fov must be in (0, pi] radians, got {self.half_fov}")

    @property
    def max_angle(self) -> float:
        """The largest ray angle (radians) that reaches the image: the image
        circle's, or else the largest the model projects validly."""
        model_limit = max_ray_angle(self.camera)
        return model_limit if self.half_fov is None else min(self.half_fov, model_limit)


def lens_from_camera_file(path) -> Lens:
    """A lens from a YAML camera file (see :mod:`conica.camera_file`); it
    lights every ray the model unprojects."""
    return Lens(name=str(Path(path)), camera=load(path))
