"""Lenses that look like real ones, to render synthetic board images through.

========== ======= =========== ===================================================
name       model   image       like
========== ======= =========== ===================================================
fisheye185 eucm    1296 x 966  the paper's Fujinon FE185C057HA-1 (Table I:
                               alpha 0.629, beta 1.02); 185 deg image circle
tumvi195   kb4     512 x 512   the TUM-VI fisheye cameras; 195 deg image circle
wide120    ucm     1024 x 768  a 120 deg (horizontal) wide-angle lens
pinhole    pinhole 640 x 480   a normal lens with mild barrel distortion
========== ======= =========== ===================================================

How the numbers were chosen:

- fisheye185: with alpha = 0.63 and beta = 1.02, eq. 11 puts the ray at
  92.5 deg from the axis at a normalised radius of 1.6111, so fu = 298 px
  puts the 185 deg circle at a radius of 480 px, just inside the 966 px
  image height (the paper's images show the circle touching the top and
  bottom). The principal point is a few pixels off the image centre and fv
  differs from fu by 0.1 %, as in real calibrations.
- tumvi195: focal length, principal point and k1..k4 of the order of the
  published TUM-VI calibrations (190 px, near the centre of 512 x 512); the
  195 deg circle (radius 319 px) is cut by the image sides, so the corners
  are black.
- wide120: UCM with xi = 0.8 puts the ray at 60 deg at a normalised radius
  of sin 60 / (cos 60 + xi) = 0.6662 (eq. 6), so fu = 768.6 px spans 120 deg
  across the 1024 px width; near the axis it is a 427 px lens (fu / (1 + xi))
  with 31 % barrel compression at the image sides. UCM rather than Double
  Sphere: over 120 deg Double Sphere's xi, alpha and fu trade off so closely
  that a calibration cannot pin them down (a fit 0.02 px from the truth had
  fu 602 instead of 404), and a preset must be recoverable.
- pinhole: 525 px focal length (about 63 deg across 640 px) with k1 = -0.08,
  k2 = 0.03: about 16 px of barrel distortion at the image corners, of the
  order of a webcam's.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Callable, Dict

from ..models import EUCM, UCM, KannalaBrandt4, Pinhole
from .lens import Lens, lens_from_camera_file

__all__ = ["PRESETS", "preset", "resolve_lens"]


def fisheye185() -> Lens:
    camera = EUCM(fu=298.0, fv=297.7, u0=650.2, v0=483.8, alpha=0.63, beta=1.02, size=(1296, 966))
    return Lens("fisheye185", camera, half_fov=math.radians(185 / 2))


def tumvi195() -> Lens:
    camera = KannalaBrandt4(fu=190.98, fv=190.97, u0=254.93, v0=256.90,
                            k1=0.00348, k2=0.000715, k3=-0.00205, k4=0.000203, size=(512, 512))
    return Lens("tumvi195", camera, half_fov=math.radians(195 / 2))


def wide120() -> Lens:
    camera = UCM(fu=768.6, fv=767.9, u0=513.1, v0=382.4, xi=0.8, size=(1024, 768))
    return Lens("wide120", camera)


def pinhole() -> Lens:
    camera = Pinhole(fu=525.0, fv=524.5, u0=321.3, v0=238.6, k1=-0.08, k2=0.03,
                     p1=0.0, p2=0.0, k3=0.0, k4=0.0, k5=0.0, k6=0.0, size=(640, 480))
    return Lens("pinhole", camera)


#: Preset name -> a function returning its :class:`Lens`.
PRESETS: Dict[str, Callable[[], Lens]] = {
    "fisheye185": fisheye185,
    "tumvi195": tumvi195,
    "wide120": wide120,
    "pinhole": pinhole,
}


def preset(name: str) -> Lens:
    """The preset lens ``name`` (one of :data:`PRESETS`)."""
    try:
        return PRESETS[name]()
    except KeyError:
        raise ValueError(f"unknown lens preset {name!r} (presets: {', '.join(PRESETS)})") from None


def resolve_lens(spec: str) -> Lens:
    """The preset named ``spec``, or else the lens of the camera file ``spec``."""
    if spec in PRESETS:
        return preset(spec)
    if Path(spec).suffix.lower() in (".yaml", ".yml") or Path(spec).exists():
        return lens_from_camera_file(spec)
    raise ValueError(f"unknown lens {spec!r}: neither a preset ({', '.join(PRESETS)}) nor a YAML camera file")
