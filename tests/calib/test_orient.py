"""Corner ids from a detection's order (conica.calib.orient.label_grid).

The true pixels of every board id come from projecting the board through a
known pinhole camera; the image is rendered from the same pose
(calib_render). A detection is simulated by re-ordering the true pixels the
ways OpenCV may return them (reversed, mirrored, transposed); the labelling
must give back the same corner for the same id."""

from __future__ import annotations

import numpy as np
import pytest
from calib_render import render
from calib_synthetic import axis_angle

import conica
from conica import Checkerboard
from conica.calib.orient import label_grid
from conica.transforms import quaternion_from_rotation, transform

CAMERA = conica.Pinhole(fu=300.0, fv=300.0, u0=191.5, v0=143.5, k1=0, k2=0, p1=0, p2=0, k3=0, k4=0, k5=0, k6=0,
                        size=(384, 288))


def view(board: Checkerboard, roll_deg: float):
    """True pixels (board id order) and the image of the board in front of
    the camera, turned about the optical axis by ``roll_deg``."""
    R = axis_angle(np.array([0.0, 0.0, 1.0]), np.radians(roll_deg)) @ axis_angle(np.array([1.0, 0.3, 0]), 0.3)
    centre = board.points.mean(axis=0)
    pose = np.concatenate([quaternion_from_rotation(R), np.array([0, 0, 0.6]) - R @ centre])
    uv, valid = CAMERA.project(transform(pose, board.points))
    assert valid.all()
    return uv, render(CAMERA, board, pose, supersample=2)


def reorderings(board: Checkerboard):
    idx = np.arange(board.num_points).reshape(board.rows, board.cols)
    out = {"as-is": idx, "reversed": idx[::-1, ::-1], "rows-flipped": idx[::-1, :], "cols-flipped": idx[:, ::-1]}
    if board.cols == board.rows:
        out.update({"transposed": idx.T, "anti-transposed": idx.T[::-1, ::-1]})
    return out


@pytest.mark.parametrize("roll_deg", [0.0, 180.0, 90.0])
def test_asymmetric_board_ids_follow_the_colours(roll_deg):
    board = Checkerboard(9, 6, 0.03)  # 9 + 6 odd: a half turn changes the colours
    truth, gray = view(board, roll_deg)
    for name, order in reorderings(board).items():
        labelled, how = label_grid(truth[order.ravel()], gray, board)
        assert how == "colour", name
        np.testing.assert_array_equal(labelled, truth, err_msg=name)


def test_symmetric_board_uses_the_x_axis_rule():
    board = Checkerboard(8, 6, 0.03)  # 8 + 6 even: the half turn looks the same
    truth, gray = view(board, 0.0)  # upright: board x along image +u
    for name, order in reorderings(board).items():
        labelled, how = label_grid(truth[order.ravel()], gray, board)
        assert how == "symmetric-rule", name
        np.testing.assert_array_equal(labelled, truth, err_msg=name)


def test_symmetric_board_upside_down_gets_the_half_turned_ids():
    # Turned by 180 deg the board's x axis points to -u; the rule picks the
    # ids of the half-turned board, whose x axis points to +u.
    board = Checkerboard(8, 6, 0.03)
    truth, gray = view(board, 180.0)
    labelled, _ = label_grid(truth, gray, board)
    np.testing.assert_array_equal(labelled, truth[::-1])


def test_square_board_with_odd_side_resolves_quarter_turns_by_colour():
    # 7 x 7: a quarter turn moves a black cell onto a white one (7 odd), a
    # half turn does not; with the handedness rule two candidates remain and
    # the x-axis rule picks the upright one.
    board = Checkerboard(7, 7, 0.03)
    truth, gray = view(board, 0.0)
    for name, order in reorderings(board).items():
        labelled, _ = label_grid(truth[order.ravel()], gray, board)
        np.testing.assert_array_equal(labelled, truth, err_msg=name)
