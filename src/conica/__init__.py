"""conica: camera models and calibration for fisheye, wide-angle and
catadioptric cameras, built around the Enhanced Unified Camera Model
(Khomutenko, Garcia, Martinet, IEEE RA-L 2016).

Conventions: docs/conventions.md. Models: docs/models.md.
"""

__version__ = "0.1.0"

from . import eucm
from .calib.calibrate import calibrate
from .camera_file import load, save
from .errors import CameraFileError
from .fov import FieldOfView, field_of_view, max_ray_angle
from .models import EUCM, MODELS, UCM, UCMD, CameraModel, DoubleSphere, KannalaBrandt4, Pinhole, model_class  # noqa: F401  (generated)
from .targets import Checkerboard

__all__ = [
    "Checkerboard", "CameraFileError", "calibrate", "CameraModel", "DoubleSphere", "EUCM", "FieldOfView", "KannalaBrandt4", "MODELS",
    "Pinhole", "UCM", "UCMD", "eucm", "field_of_view", "load", "max_ray_angle", "model_class", "save",
]
