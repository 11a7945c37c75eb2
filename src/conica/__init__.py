"""conica: camera models and calibration for fisheye, wide-angle and
catadioptric cameras, built around the Enhanced Unified Camera Model
(Khomutenko, Garcia, Martinet, IEEE RA-L 2016).

Conventions: docs/conventions.md. Models: docs/models.md.
"""

__version__ = "0.1.0"

from . import eucm
from .calib.calibrate import calibrate
from .calib.rig_calibrate import calibrate_rig
from .camera_file import load, save
from .errors import CameraFileError
from .fov import FieldOfView, field_of_view, max_ray_angle
from .models import CLOSED_FORM_MODELS, MODELS, CameraModel, model_class
from .rig import Rig, load_rig, save_rig
from .targets import Checkerboard

# One class per model of the C++ registry (conica.EUCM, conica.KannalaBrandt4, ...).
globals().update({cls.__name__: cls for cls in MODELS.values()})

__all__ = [
    "CLOSED_FORM_MODELS", "Checkerboard", "CameraFileError", "CameraModel", "FieldOfView", "MODELS", "Rig",
    "calibrate", "calibrate_rig", "eucm", "field_of_view", "load", "load_rig", "max_ray_angle", "model_class", "save",
    "save_rig",
] + [cls.__name__ for cls in MODELS.values()]
