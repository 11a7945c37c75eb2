"""What every format module shares: the cameras a file holds, the checks of
its fields, and the refusal of a model the format cannot hold.

A reader returns a list of :class:`RigCamera`: each camera with its pose in
the rig (``T_cam_rig``, ``qw qx qy qz tx ty tz``; the rig frame is camera 0's,
docs/conventions.md), or None where the format gives no pose. Every problem
is a :class:`~conica.errors.CameraFileError` naming the file and the field.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, List, Optional, Sequence, Union

import numpy as np

from ..camera_file import number_field
from ..errors import CameraFileError, UnsupportedModelError
from ..limits import MAX_CAMERA_FILE_BYTES
from ..models import CameraModel
from ..reading import brief, read_text

__all__ = ["RigCamera", "read_camera_text", "numbers_field", "refuse_model", "nearest_model", "one_camera",
           "image_size"]

PathLike = Union[str, os.PathLike]

#: For each model, the others in the order a format that cannot hold it should
#: offer them: exact conversions first (UCM is EUCM with beta = 1), then the
#: closest shapes of projection.
_NEAREST = {
    "ucm": ("eucm", "ucmd", "ds", "kb4", "fov", "pinhole"),
    "eucm": ("ds", "kb4", "ucm", "ucmd", "fov", "pinhole"),
    "ds": ("eucm", "kb4", "ucm", "ucmd", "fov", "pinhole"),
    "ucmd": ("eucm", "ds", "kb4", "ucm", "fov", "pinhole"),
    "kb4": ("eucm", "ds", "fov", "ucm", "ucmd", "pinhole"),
    "fov": ("kb4", "eucm", "ds", "ucm", "ucmd", "pinhole"),
    "pinhole": ("kb4", "eucm", "ds", "ucmd", "ucm", "fov"),
    # No other tool's file holds conica's splined model; its closed form is EUCM.
    "eucm_spline": ("eucm", "ds", "kb4", "ucm", "ucmd", "fov", "pinhole"),
    # No other tool's file holds ccrs's tilted EUCM (ccrs writes its own); EUCM is it without the tilt.
    "eucmt": ("eucm", "ucmd", "ds", "kb4", "ucm", "fov", "pinhole"),
}


@dataclass(frozen=True)
class RigCamera:
    """A camera of a file and its pose ``T_cam_rig`` (7,), or None where the file has none."""

    camera: CameraModel
    T_cam_rig: Optional[np.ndarray] = None


def read_camera_text(path: PathLike, what: str, max_bytes: int = MAX_CAMERA_FILE_BYTES) -> str:
    """The text of the calibration file ``path``: a regular file of at most
    ``max_bytes`` (:data:`~conica.limits.MAX_CAMERA_FILE_BYTES` unless the
    format needs more), UTF-8."""
    return read_text(path, max_bytes, lambda problem: CameraFileError(path, "", problem), what)


def numbers_field(path: PathLike, field: str, value: Any, counts: Sequence[int]) -> List[float]:
    """``value`` as a list of finite numbers whose length is one of ``counts``."""
    if not isinstance(value, (list, tuple)):
        raise CameraFileError(path, field, f"expected a list of {' or '.join(map(str, counts))} numbers, "
                                           f"got {brief(value)}")
    if len(value) not in counts:
        raise CameraFileError(path, field, f"expected {' or '.join(map(str, counts))} numbers, got {len(value)}")
    return [number_field(path, f"{field}[{k}]", v) for k, v in enumerate(value)]


def nearest_model(model: str, holds: Sequence[str]) -> str:
    """The model of ``holds`` nearest to ``model`` (see ``_NEAREST``)."""
    return next(m for m in _NEAREST[model] if m in holds)


def refuse_model(format_name: str, camera: CameraModel, holds: Sequence[str],
                 detail: str = "") -> UnsupportedModelError:
    """The error for a ``camera`` that ``format_name`` cannot hold (it holds
    the models ``holds``), naming the nearest one and how to convert to it."""
    nearest = nearest_model(camera.model, holds)
    how = "exactly" if (camera.model, nearest) == ("ucm", "eucm") else "by a fit over the field of view"
    return UnsupportedModelError(
        f"{format_name} cannot hold a {camera.model} camera{detail} (it holds {', '.join(holds)}); the nearest "
        f"it holds is {nearest}: 'conica convert IN --model {nearest} --out OUT' converts {how}")


def one_camera(format_name: str, cameras: Sequence[RigCamera]) -> CameraModel:
    """The one camera of a format that holds one camera a file."""
    if len(cameras) != 1:
        raise UnsupportedModelError(f"{format_name} holds one camera a file, got {len(cameras)}")
    return cameras[0].camera


def image_size(camera: CameraModel, format_name: str):
    """``camera.size``; a format file needs one."""
    if camera.size is None:
        raise UnsupportedModelError(f"{format_name} needs the image size; the camera has none")
    return camera.size
