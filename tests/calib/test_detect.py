"""Checkerboard detection in rendered images (conica.calib.detect).

The truth is the projection of the board's corners through the camera the
image was rendered with (calib_render), so the detector is measured against
exact corner positions."""

from __future__ import annotations

import functools

import cv2
import numpy as np
import pytest
from calib_render import render
from calib_synthetic import axis_angle

import conica
from conica import Checkerboard
from conica.calib import detect as detect_module
from conica.calib.detect import detect_checkerboard
from conica.transforms import quaternion_from_rotation, transform

BOARD = Checkerboard(9, 6, 0.03)
#: Rendered with 3 x 3 supersampling and a light blur: both OpenCV detectors
#: land within a few hundredths of a pixel on average (measured 0.02-0.05 px;
#: docs/calibration.md); 0.15 px mean and 0.5 px worst leave room for the blur.
MEAN_TOL_PX, MAX_TOL_PX = 0.15, 0.5

CAMERAS = {}
CAMERAS["pinhole"] = conica.Pinhole(fu=420.0, fv=420.0, u0=321.0, v0=238.0, k1=-0.08, k2=0.03, p1=0, p2=0, k3=0,
                                    k4=0, k5=0, k6=0, size=(640, 480))
CAMERAS["fisheye"] = conica.EUCM(fu=200.0, fv=200.2, u0=322.0, v0=241.0, alpha=0.63, beta=1.02, size=(640, 480))


@functools.lru_cache(maxsize=None)
def shot(camera_name: str, view_deg: float, roll_deg: float = 0.0, distance: float = 0.45):
    """True corners and the rendered image of the board seen ``view_deg`` off axis."""
    camera = CAMERAS[camera_name]
    d = axis_angle(np.array([0.0, 1.0, 0.0]), np.radians(view_deg)) @ np.array([0.0, 0.0, 1.0])
    R = (axis_angle(np.array([0.0, 1.0, 0.0]), np.radians(view_deg))
         @ axis_angle(np.array([0.0, 0.0, 1.0]), np.radians(roll_deg)) @ axis_angle(np.array([1.0, 0, 0]), 0.25))
    pose = np.concatenate([quaternion_from_rotation(R), distance * d - R @ BOARD.points.mean(axis=0)])
    truth, valid = camera.project(transform(pose, BOARD.points))
    assert valid.all()
    image = cv2.GaussianBlur(render(camera, BOARD, pose, supersample=3), (0, 0), 0.6)
    image.setflags(write=False)
    return truth, image


def assert_close_to_truth(corners, truth):
    err = np.linalg.norm(corners - truth, axis=1)
    assert err.mean() < MEAN_TOL_PX and err.max() < MAX_TOL_PX, (err.mean(), err.max())


@pytest.mark.parametrize("roll_deg", [0.0, 180.0])
def test_pinhole_corners_and_ids(roll_deg):
    truth, image = shot("pinhole", 10.0, roll_deg)
    det = detect_checkerboard(image, BOARD)
    assert det is not None and det.orientation == "colour"
    assert_close_to_truth(det.corners_px, truth)  # right pixels under the right ids, even upside down


def test_fisheye_board_seen_far_off_axis():
    truth, image = shot("fisheye", 55.0, distance=0.3)
    det = detect_checkerboard(image, BOARD)
    assert det is not None
    assert_close_to_truth(det.corners_px, truth)


def test_sector_detector_when_the_classic_one_fails(monkeypatch):
    truth, image = shot("pinhole", 10.0)
    monkeypatch.setattr(detect_module.cv2, "findChessboardCorners", lambda *a, **k: (False, None))
    det = detect_checkerboard(image, BOARD)
    assert det is not None and det.method == "sb"
    assert_close_to_truth(det.corners_px, truth)


#: Corners 8.5 px apart: both detectors lose accuracy (measured here: SB
#: 0.16 px mean, classic + cornerSubPix 0.30 px).
SMALL_MEAN_TOL_PX = 0.2


def test_tiny_squares_take_the_sector_detectors_corners():
    # 1.4 m away the corners are 8.5 px apart, under SB_BELOW_SPACING_PX.
    truth, image = shot("pinhole", 10.0, distance=1.4)
    det = detect_checkerboard(image, BOARD)
    assert det is not None and det.method == "sb"
    assert np.linalg.norm(det.corners_px - truth, axis=1).mean() < SMALL_MEAN_TOL_PX


def test_large_squares_take_the_classic_corners():
    _, image = shot("pinhole", 10.0)
    assert detect_checkerboard(image, BOARD).method == "classic"


def test_no_board_in_the_image():
    blank = np.full((240, 320), 128, np.uint8)
    assert detect_checkerboard(blank, BOARD) is None


def test_wrong_board_size_is_not_found():
    _, image = shot("pinhole", 10.0)
    assert detect_checkerboard(image, Checkerboard(10, 7, 0.03)) is None
