"""Rectifying a stereo pair of a rig into two views whose rows are epipolar.

The rectified frame: its x axis along the baseline, from the left camera's
centre to the right's; its y axis perpendicular to x and to the mean of the
two optical axes (so it stays near both cameras' y); z = x cross y. Both
views share that orientation, so a point seen at pixel ``(u, v)`` of the left
view lies on row ``v`` of the right view too:

- pinhole views: the classic rectification (Fusiello et al. 2000); the
  right view's ray is the left's shifted by the baseline along x.
- equirectangular or cylindrical views turning about x (``about="x"``,
  :mod:`conica.rectify`): a row is the angle about the baseline, i.e. one
  epipolar plane, at any field of view, past 180 deg too.

Each view's ``R_source_from_virtual`` is ``R_cam_rect`` of its own camera,
so :func:`conica.rectify.rectify_maps` and :func:`~conica.rectify.map_points`
work with it unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

import numpy as np

from ..errors import InputError
from ..models import CameraModel
from ..rectify import View, angles_from_rotation, make_view, map_points, rectify_maps
from ..rig import Rig
from ..transforms import pose_rotation

__all__ = ["KINDS", "RectifiedPair", "rectifying_rotation", "rectify_pair", "row_differences"]

#: The kinds of rectified view, and the axis each turns about.
KINDS = {"pinhole": "y", "equirect": "x", "cylindrical": "x"}


@dataclass(frozen=True)
class RectifiedPair:
    """Two views of one kind, one orientation, ``baseline`` apart along x."""

    kind: str
    names: Tuple[str, str]  #: the rig's names of the left and right cameras
    cameras: Tuple[CameraModel, CameraModel]
    views: Tuple[View, View]  #: each with R_source_from_virtual = R_cam_rect of its camera
    baseline: float  #: metres, as the rig
    R_left_rect: np.ndarray  #: the rectified frame in the left camera's (3 x 3)
    #: (map_x, map_y, mask) of each side for cv2.remap, or None when not asked for
    maps: Optional[Tuple[Tuple[np.ndarray, np.ndarray, np.ndarray], ...]] = None

    def rectify(self, left_image: np.ndarray, right_image: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """The two images re-rendered as the views (masked pixels black)."""
        import cv2

        if self.maps is None:
            raise ValueError("this RectifiedPair was made with maps=False")
        return tuple(cv2.remap(img, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
                     for img, (mx, my, _) in zip((left_image, right_image), self.maps))


def rectifying_rotation(rig: Rig, left: str, right: str) -> Tuple[np.ndarray, np.ndarray, float]:
    """``(R_left_rect, R_right_rect, baseline)`` of the module text."""
    T = rig.T_cam_cam(right, left)  # X_right = R X_left + t
    R, t = pose_rotation(T), T[4:]
    centre = -R.T @ t  # the right camera's centre in the left frame
    baseline = float(np.linalg.norm(centre))
    if not baseline > 0:
        raise InputError(f"cameras {left} and {right} share one centre: no baseline to rectify along")
    x = centre / baseline
    forward = np.array([0.0, 0.0, 1.0]) + R.T @ np.array([0.0, 0.0, 1.0])
    y = np.cross(forward, x)
    if np.linalg.norm(y) < 1e-6:
        raise InputError(f"the baseline of {left} and {right} lies along their optical axes; "
                         "rectification needs a sideways baseline")
    y /= np.linalg.norm(y)
    R_left_rect = np.stack([x, y, np.cross(x, y)], axis=1)
    return R_left_rect, R @ R_left_rect, baseline


def _default_focal(cameras: Sequence[CameraModel]) -> float:
    """Pixels per unit (per radian on angular axes) near the axis: the mean of
    the cameras' du/dx on their optical axis, so the views keep their
    resolution there. That is fu for most models, not for all: UCM's and
    UCM-D's is fu / (1 + xi) (eq. 6 near the axis)."""
    return float(np.mean([c.project(np.array([0.0, 0.0, 1.0]), jacobians=True)[2][0, 0] for c in cameras]))


def rectify_pair(rig: Rig, left: Optional[str] = None, right: Optional[str] = None, kind: str = "pinhole", *,
                 size: Optional[Sequence[int]] = None, fov_deg: Optional[float] = None,
                 focal: Optional[float] = None, maps: bool = True) -> RectifiedPair:
    """The rectified pair of cameras ``left`` and ``right`` of ``rig`` (default
    its first two), as views of ``kind`` (:data:`KINDS`).

    ``size`` defaults to the left camera's image size; give ``fov_deg`` (the
    horizontal field) or ``focal``, else the focal length is the cameras'
    mean ``fu``. With ``maps`` (default) the remap maps of both sides
    (:func:`conica.rectify.rectify_maps`) are computed too.
    """
    if kind not in KINDS:
        raise InputError(f"unknown rectified view '{kind}' (known: {', '.join(KINDS)})")
    if len(rig.names) < 2:
        raise InputError(f"a stereo pair needs two cameras; the rig has {len(rig.names)} ({', '.join(rig.names)})")
    left = rig.names[0] if left is None else left
    right = rig.names[1] if right is None else right
    if left == right:
        raise InputError(f"the left and right cameras are both {left}")
    for name in (left, right):
        if name not in rig.names:
            raise InputError(f"no camera '{name}' in the rig (cameras: {', '.join(rig.names)})")
    cameras = (rig.cameras[rig.index(left)], rig.cameras[rig.index(right)])
    for name, cam in zip((left, right), cameras):
        if cam.size is None:
            raise InputError(f"camera {name} has no image size")
    R_left_rect, R_right_rect, baseline = rectifying_rotation(rig, left, right)
    size = cameras[0].size if size is None else size
    if fov_deg is None and focal is None:
        focal = _default_focal(cameras)
    views = []
    for R in (R_left_rect, R_right_rect):
        yaw, pitch, roll = angles_from_rotation(R)
        try:
            views.append(make_view(kind, size, fov_deg=fov_deg, focal=focal, yaw_deg=yaw, pitch_deg=pitch,
                                   roll_deg=roll, about=KINDS[kind]))
        except ValueError as e:
            raise InputError(str(e)) from None
    pair_maps = tuple(rectify_maps(c, v) for c, v in zip(cameras, views)) if maps else None
    return RectifiedPair(kind, (left, right), cameras, (views[0], views[1]), baseline, R_left_rect, pair_maps)


def row_differences(pair: RectifiedPair, uv_left: np.ndarray, uv_right: np.ndarray) -> np.ndarray:
    """``v_left - v_right`` in the rectified views of the same points seen at
    pixels ``uv_left`` and ``uv_right`` ``(n, 2)`` of the original cameras
    (zero for a perfect calibration); NaN where a point leaves a view."""
    a, _ = map_points(pair.cameras[0], uv_left, pair.views[0])
    b, _ = map_points(pair.cameras[1], uv_right, pair.views[1])
    return a[..., 1] - b[..., 1]
