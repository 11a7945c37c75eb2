"""The paper's Fig. 8 and 9 as measurements on real images: the left camera
of ../shared/data/opencv_fisheye_stereo_jy (1280 x 800, about 132 deg
horizontal), undistorted with a KB4 camera built from OpenCV's published
calibration of it (data README: an independent fixture, not conica's own
calibration). The 8 x 6 board is detected in the undistorted images with
cv2.findChessboardCornersSB, and every row and column of corners must be
straight: RMS distance to its best-fit line below 0.3 px in the virtual
camera, whose focal length equals the source's (558 px), so the pixels are
comparable.

Images: smaller boards 8-25 deg from the axis (025, 028, 029,
030) for the central view; the two boards nearest the border (022 and 023,
centres 46-47 deg from the axis, corners within 125 px of the right edge)
for views rotated toward them. The close-up boards of images 000-024 have
worst lines up to 0.6 px with this calibration: see docs/geometry.md.
"""

import math
import os
from pathlib import Path

import cv2
import numpy as np
import pytest
from _geometry_render import detect_board, row_and_column_rms

import conica
from conica.rectify import PinholeView, rectify_image


def _data_dir():
    root = Path(os.environ["CONICA_DATA"]) if "CONICA_DATA" in os.environ else \
        Path(__file__).resolve().parents[2].parent / "shared" / "data"
    return root / "opencv_fisheye_stereo_jy" / "left"


LEFT = _data_dir()
pytestmark = pytest.mark.skipif(not LEFT.is_dir(), reason=f"real fisheye images not found at {LEFT}")

BOARD = conica.Checkerboard(8, 6, 0.0244)
STRAIGHT_PX = 0.3  # issue 5
FOCAL_PX = 558.0  # the source's focal length: virtual pixels the size of real ones at the centre
CENTRAL = ["025", "028", "029", "030"]
BORDER = ["022", "023"]


def _camera():
    return conica.KannalaBrandt4(fu=558.478, fv=560.507, u0=620.459, v0=381.939, k1=-0.0014613, k2=-0.0032986,
                                 k3=0.0060576, k4=-0.0037421, size=(1280, 800))


def _image(name):
    image = cv2.imread(str(LEFT / f"stereo_pair_{name}.jpg"), cv2.IMREAD_GRAYSCALE)
    assert image is not None
    return image


def _raw_corners(image):
    """The board in the distorted image (classic detector + sub-pixel refinement), to aim the view."""
    ok, corners = cv2.findChessboardCorners(image, (BOARD.cols, BOARD.rows))
    assert ok
    corners = cv2.cornerSubPix(image, corners, (5, 5), (-1, -1),
                               (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-3))
    return corners.reshape(-1, 2).astype(np.float64)


def _view_toward(camera, uv):
    """A 640 x 640 pinhole view turned to the ray of pixel uv (yaw, then pitch)."""
    ray, _ = camera.unproject(uv)
    yaw = math.degrees(math.atan2(ray[0], ray[2]))
    pitch = math.degrees(math.atan2(-ray[1], math.hypot(ray[0], ray[2])))
    return PinholeView(size=(640, 640), focal=FOCAL_PX, yaw_deg=yaw, pitch_deg=pitch)


@pytest.mark.parametrize("name", CENTRAL)
def test_fig8_central_view_rows_and_columns_are_straight(name):
    image = _image(name)
    out = rectify_image(image, _camera(), PinholeView(size=(1280, 800), focal=FOCAL_PX))
    corners = detect_board(out, BOARD)
    assert corners is not None, f"board not found in undistorted image {name}"
    assert row_and_column_rms(corners, BOARD.cols, BOARD.rows).max() < STRAIGHT_PX


@pytest.mark.parametrize("name", BORDER)
def test_fig9_rotated_view_of_a_border_board_rows_and_columns_are_straight(name):
    camera, image = _camera(), _image(name)
    raw = _raw_corners(image)
    ray, _ = camera.unproject(raw.mean(0))
    assert math.degrees(math.acos(ray[2])) > 45  # the board is toward the border ...
    assert raw[:, 0].max() > 1280 - 130  # ... and reaches within 130 px of the right edge
    out = rectify_image(image, camera, _view_toward(camera, raw.mean(0)))
    corners = detect_board(out, BOARD)
    assert corners is not None, f"board not found in the rotated view of image {name}"
    assert row_and_column_rms(corners, BOARD.cols, BOARD.rows).max() < STRAIGHT_PX


@pytest.mark.parametrize("name", CENTRAL[:1] + BORDER[:1])
def test_the_distorted_rows_and_columns_are_not_straight(name):
    # The criterion can fail: in the fisheye image itself the same lines miss it.
    assert row_and_column_rms(_raw_corners(_image(name)), BOARD.cols, BOARD.rows).max() > STRAIGHT_PX
