"""The correction field of the splined model (``eucm_spline``,
cpp/include/conica/models/eucm_spline.hpp): which parameters are its control
values, and how large the field is, for the tables that list a camera's
parameters one by one (288 control values are summarised in one line), and
the line on the closed-form EUCM a calibration fits beside it.
"""

from __future__ import annotations

from typing import Dict, Mapping

import numpy as np

from .models import MODELS, CameraModel

__all__ = ["CLOSED_FORM_FILE", "is_control_value", "field_size_px", "field_text", "closed_form_line"]

#: The prefixes of the control values' names (du_I_J, dv_I_J).
CONTROL_PREFIXES = ("du_", "dv_")
#: The file a calibration writes beside a camera with a field: the closed-form
#: EUCM fitted to it over the covered field (conica.calib.calibrate).
CLOSED_FORM_FILE = "camera_eucm.yaml"


def is_control_value(name: str) -> bool:
    """Whether ``name`` is a control value of a correction field."""
    return name.startswith(CONTROL_PREFIXES)


def field_size_px(camera: CameraModel, rays: int = 4000) -> Dict[str, float]:
    """The correction's length in pixels, largest and RMS, over directions
    spread uniformly in solid angle within the camera's field (its projection
    minus that of its EUCM core); empty for a camera without a field."""
    names = [n for n in camera.param_names if is_control_value(n)]
    if not names:
        return {}
    params = camera.params_dict()
    theta_max = params["theta_max"]
    k = np.arange(rays) + 0.5
    cos_theta = 1 - (1 - np.cos(theta_max)) * k / rays  # uniform in solid angle up to theta_max
    phi = k * np.pi * (3 - np.sqrt(5))  # the golden angle: a spiral without clusters
    sin_theta = np.sqrt(1 - cos_theta ** 2)
    d = np.stack([sin_theta * np.cos(phi), sin_theta * np.sin(phi), cos_theta], axis=1)
    core = MODELS["eucm"].from_params(camera.params[:6])
    uv, valid = camera.project(d)
    uv_core, valid_core = core.project(d)
    ok = valid & valid_core
    length = np.linalg.norm(uv[ok] - uv_core[ok], axis=1)
    if length.size == 0:
        return {}
    return {"max_px": float(length.max()), "rms_px": float(np.sqrt(np.mean(length ** 2)))}


def field_text(camera: CameraModel) -> str:
    """One line on the camera's correction field, or '' without one."""
    size = field_size_px(camera)
    if not size:
        return ""
    count = sum(is_control_value(n) for n in camera.param_names)
    field_deg = np.degrees(camera.params_dict()["theta_max"])
    return (f"correction field: {count} control values over theta <= {field_deg:.1f} deg, "
            f"its length up to {size['max_px']:.3f} px (RMS {size['rms_px']:.3f} px)")


def closed_form_line(difference: Mapping[str, float]) -> str:
    """The line on the closed-form EUCM beside a splined camera, from its
    projection difference over the covered region."""
    return (f"closed-form EUCM fitted to it over the covered field ({CLOSED_FORM_FILE}): it projects a median "
            f"{difference['median_px']:.3f} px (95 % {difference['p95_px']:.3f} px) from this camera over the "
            "covered region")
