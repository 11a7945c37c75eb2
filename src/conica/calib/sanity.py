"""Checks of a calibration's corners and result before anything is returned or written.

:func:`check_corners_inside`: every corner lies in the image, or the input
is wrong (scaled coordinates, another image size); an
:class:`~conica.errors.InputError` names the frame and the corner.

:func:`result_warnings`: a result that no camera could have raises
:class:`~conica.errors.CalibrationError` (an RMS error above
:data:`MAX_RMS_DIAGONAL_FRACTION` of the image diagonal, a principal point
outside the image, a focal length outside :data:`FOCAL_WIDTHS` image
widths); one that may be right but is suspect gets warnings (an RMS above
:data:`WARN_RMS_PX`, a free parameter on one of its model's bounds, fewer
than :data:`MIN_USED_FRACTION` of the frames used), which the pipeline logs
and records in ``CalibrationResult.warnings`` and camera.yaml.
"""

from __future__ import annotations

from typing import List

import numpy as np

from ..errors import CalibrationError, InputError
from .observations import Observations
from .result import CalibrationResult

__all__ = ["PIXEL_HALF", "MAX_RMS_DIAGONAL_FRACTION", "FOCAL_WIDTHS", "WARN_RMS_PX", "ON_BOUND",
           "MIN_USED_FRACTION", "check_corners_inside", "result_warnings"]

#: Pixel centres are at whole coordinates from (0, 0) (docs/conventions.md)
#: and a pixel reaches half a pixel around its centre, so a w x h image
#: covers [-0.5, w - 0.5] x [-0.5, h - 0.5].
PIXEL_HALF = 0.5
#: Corners are found to a fraction of a pixel and a model that does not fit
#: the lens misses by a few pixels; an RMS error of 5 % of the diagonal
#: (40 px on a 640 x 480 image) is neither: mislabelled corners, or corners
#: of another camera or image size.
MAX_RMS_DIAGONAL_FRACTION = 0.05
#: Focal lengths in image widths. At 0.01 widths a pinhole's image would
#: span 177.7 degrees and a stereographic fisheye's 350 (r = 2 f tan(theta/2)),
#: beyond any lens; at 100 widths the image spans 0.57 degrees, a telescope
#: that a board in front of it cannot calibrate.
FOCAL_WIDTHS = (0.01, 100.0)
#: Checkerboard corners fit a good model to 0.2-0.5 px (the paper's Table I:
#: 0.14-0.33 px per axis); above 1 px the model does not fit the lens or the
#: corners are poor, but the camera may still be usable.
WARN_RMS_PX = 1.0
#: A free parameter within this distance of a bound (relative to the bound,
#: absolute below 1) is on it: the solver stopped it there, so the data asked
#: for a value the model does not allow (Ceres leaves it on the bound or
#: within rounding of it: 1.7e-12 for UCM's xi on a pincushion lens).
ON_BOUND = 1e-6
#: Fewer than half of the frames used (rejected, or no board found) says
#: that the detection or the model fails on most of the data.
MIN_USED_FRACTION = 0.5


def check_corners_inside(obs: Observations) -> None:
    """Raises InputError naming the first frame and corner outside the image."""
    w, h = obs.image_size
    for f in obs.frames:
        u, v = f.corners_px[:, 0], f.corners_px[:, 1]
        outside = (u < -PIXEL_HALF) | (u > w - 1 + PIXEL_HALF) | (v < -PIXEL_HALF) | (v > h - 1 + PIXEL_HALF)
        if outside.any():
            k = int(np.argmax(outside))
            raise InputError(f"{f.name}: corner {f.ids[k]} at ({u[k]:.6g}, {v[k]:.6g}) px is outside the {w}x{h} "
                             f"image ({int(outside.sum())} of its {outside.size} corners are)")


def result_warnings(result: CalibrationResult) -> List[str]:
    """The warnings of ``result`` (see the module text); raises CalibrationError
    where it is no camera."""
    cam = result.camera
    w, h = cam.size
    p = cam.params_dict()
    problems = []
    diagonal = float(np.hypot(w, h))
    if not result.rms_px <= MAX_RMS_DIAGONAL_FRACTION * diagonal:
        problems.append(f"its RMS error {result.rms_px:.4g} px is above {100 * MAX_RMS_DIAGONAL_FRACTION:g} % of "
                        f"the image diagonal ({MAX_RMS_DIAGONAL_FRACTION * diagonal:.1f} px)")
    if not (-PIXEL_HALF <= p["u0"] <= w - 1 + PIXEL_HALF and -PIXEL_HALF <= p["v0"] <= h - 1 + PIXEL_HALF):
        problems.append(f"its principal point ({p['u0']:.6g}, {p['v0']:.6g}) px is outside the {w}x{h} image")
    low, high = FOCAL_WIDTHS
    for name in ("fu", "fv"):
        if not low * w <= p[name] <= high * w:
            problems.append(f"its focal length {name} = {p[name]:.6g} px is outside {low:g} to {high:g} image widths "
                            f"({low * w:.6g} to {high * w:.6g} px)")
    if problems:
        raise CalibrationError(f"the {cam.model} calibration is not a camera: " + "; ".join(problems)
                               + "; no camera written")
    warnings = []
    if result.rms_px > WARN_RMS_PX:
        warnings.append(f"the RMS error {result.rms_px:.4g} px is above {WARN_RMS_PX:g} px: the {cam.model} model "
                        "may not fit this lens, or the corners are poor")
    cls = type(cam)
    for name, value, lower, upper in zip(cam.param_names, cam.params, cls.lower_bounds, cls.upper_bounds):
        if name in result.fixed:
            continue
        for side, bound in (("lower", lower), ("upper", upper)):
            if np.isfinite(bound) and abs(value - bound) <= ON_BOUND * max(1.0, abs(bound)):
                warnings.append(f"{name} = {value:.6g} is on its {side} bound {bound:g}: the data ask for a value "
                                f"the {cam.model} model does not allow")
    if result.frames_used < MIN_USED_FRACTION * result.frames_total:
        rejected = sum(f.status != "used" for f in result.frames)
        warnings.append(f"only {result.frames_used} of {result.frames_total} frames were used ({rejected} rejected, "
                        f"{result.frames_total - len(result.frames)} without a board)")
    return warnings
