"""Rectification of rendered fisheye images with known truth: the virtual
pinhole view equals the image a pinhole camera would take, and the board's
rows and columns come out straight (the paper's Fig. 8, and Fig. 9 with a
rotated view)."""

import math

import cv2
import numpy as np
import pytest
from _geometry_render import detect_board, look_at_pose, render_board, row_and_column_rms
from _geometry_scenes import fisheye_185

import conica
from conica.rectify import PinholeView, rectify_image

BOARD = conica.Checkerboard(8, 6, 0.06)
#: Straightness criterion of issue 5 (RMS distance to the best-fit line).
STRAIGHT_PX = 0.3
#: Whole-image alignment with a direct render: phase correlation of two
#: renders of the same scene resolves shifts far below a pixel.
ALIGNED_PX = 0.1

CASES = {
    # Fig. 8: a board near the centre, a central view.
    "central": dict(direction=(-0.2, 0.1, 1.0), roll=-0.4, distance=0.7,
                    view=PinholeView(size=(800, 600), fov_deg=90)),
    # Fig. 9: a board 75 deg to the right, out of any central pinhole view; the view turns to it.
    "border": dict(direction=(math.sin(math.radians(75)) * math.cos(math.radians(10)), math.sin(math.radians(10)),
                              math.cos(math.radians(75)) * math.cos(math.radians(10))), roll=0.0, distance=0.6,
                   view=PinholeView(size=(640, 640), fov_deg=80, yaw_deg=75, pitch_deg=-10)),
}


@pytest.fixture(scope="module", params=list(CASES))
def rendered(request):
    case = CASES[request.param]
    camera = fisheye_185()
    R, t = look_at_pose(case["direction"], case["distance"], BOARD, roll=case["roll"])
    view = case["view"]
    Rv = view.R_source_from_virtual
    return dict(camera=camera, view=view, R=R, t=t,
                fisheye=render_board(camera, BOARD, R, t, supersample=2),
                direct=render_board(view.as_camera(), BOARD, Rv.T @ R, Rv.T @ t, supersample=2),
                truth=view.project((BOARD.points @ R.T + t) @ Rv)[0])


def test_rectified_image_aligns_with_a_direct_pinhole_render(rendered):
    out = rectify_image(rendered["fisheye"], rendered["camera"], rendered["view"])
    (dx, dy), _ = cv2.phaseCorrelate(rendered["direct"].astype(np.float64), out.astype(np.float64))
    assert math.hypot(dx, dy) < ALIGNED_PX


def test_rows_and_columns_are_straight_in_the_view(rendered):
    out = rectify_image(rendered["fisheye"], rendered["camera"], rendered["view"])
    corners = detect_board(out, BOARD)
    assert corners is not None
    assert row_and_column_rms(corners, BOARD.cols, BOARD.rows).max() < STRAIGHT_PX


def test_detected_corners_are_where_the_view_projects_the_board(rendered):
    out = rectify_image(rendered["fisheye"], rendered["camera"], rendered["view"])
    corners = detect_board(out, BOARD)
    truth = rendered["truth"]
    if np.abs(corners - truth).max() > np.abs(corners[::-1] - truth).max():  # 8 x 6 is symmetric under a half turn
        corners = corners[::-1]
    assert np.sqrt(np.mean(np.sum((corners - truth) ** 2, axis=1))) < STRAIGHT_PX


def test_rows_and_columns_are_curved_in_the_fisheye_image(rendered):
    # The same criterion on the distorted projection fails: straightness is the rectification's doing.
    uv, ok = rendered["camera"].project(BOARD.points @ rendered["R"].T + rendered["t"])
    assert ok.all()
    assert row_and_column_rms(uv, BOARD.cols, BOARD.rows).max() > 2 * STRAIGHT_PX


def test_border_board_is_outside_a_central_view():
    # Why Fig. 9 needs the rotation: a central 90-deg pinhole view cannot show that board at all.
    case = CASES["border"]
    R, t = look_at_pose(case["direction"], case["distance"], BOARD)
    uv, ok = PinholeView(size=(800, 600), fov_deg=90).project(BOARD.points @ R.T + t)
    assert not ((uv[:, 0] >= 0) & (uv[:, 0] <= 799) & ok).any()
