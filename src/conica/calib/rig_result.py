"""The result of a rig calibration (:mod:`conica.calib.rig_calibrate`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

import numpy as np

from ..rig import Rig
from .matching import FrameMatch
from .result import CalibrationResult

__all__ = ["RigCameraReport", "RigResult"]


@dataclass
class RigCameraReport:
    """One camera of a rig's joint fit."""

    name: str
    single: CalibrationResult  #: its calibration alone (step 1), the joint fit's start
    rms_px: float  #: over its corners the joint fit kept
    sigma_px: Tuple[float, float]
    corners_used: int
    frames_used: int  #: rig frames in which it saw the board and which the fit kept
    stddev: Dict[str, float]  #: of its intrinsics in the joint fit (empty: see covariance_message)
    covariance_message: str
    #: of its T_cam_rig: rx ry rz (degrees, the rotation vector of a left
    #: perturbation) and tx ty tz (the target's units); empty for camera 0 or see extrinsics_message
    extrinsics_stddev: Dict[str, float] = field(default_factory=dict)
    extrinsics_covariance: Optional[np.ndarray] = None  #: (6, 6): radians, then the target's units
    extrinsics_message: str = ""
    fixed: Tuple[str, ...] = ()  #: its intrinsics held fixed
    threshold_px: float = float("nan")  #: the outlier threshold of the fit's last round for its corners


@dataclass
class RigResult:
    rig: Rig
    cameras: List[RigCameraReport]
    frames: FrameMatch  #: per rig frame, camera name -> index into that camera's observations
    frames_rejected: Dict[int, str]  #: rig frame -> why the fit left it out
    T_rig_board: np.ndarray  #: (K, 7) per rig frame, NaN rows where not used
    solve_s: float
    iterations: int
    #: per corner: (camera, image, id, u, v, du, dv, status) with du, dv = projected - observed
    residual_rows: List[tuple] = field(default_factory=list)
    warnings: List[str] = field(default_factory=list)
    #: per rig frame, camera name -> the image of it (the cameras that saw the target in it)
    frame_images: List[Dict[str, str]] = field(default_factory=list)
    #: (2,) the board's bow b_x, b_y, metres (conica.bow), (K, 2) per board of a multi-board target; None: flat
    bow: Optional[np.ndarray] = None
    bow_covariance: Optional[np.ndarray] = None  #: (2, 2), (K, 2, 2), or None

    @property
    def frames_used(self) -> int:
        """Rig frames the fit kept (those with a target pose)."""
        return int((~np.isnan(self.T_rig_board[:, 0])).sum())

    @property
    def frames_shared(self) -> int:
        """Rig frames in which two or more cameras saw the target."""
        return sum(1 for f in self.frames if len(f) > 1)
