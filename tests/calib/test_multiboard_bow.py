"""The bow of each board of a multi-board target (issue 15: "for every
target kind"): the basis of a turned board written out by hand, exact
corners of a cube corner whose boards bow differently, a board the views
do not see held flat, and camera.yaml's list of per-board bows read back.
Golden values: the bent corners are computed here from mrcal's parabolas
in each board's own frame (not with conica.bow)."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from conica import MODELS, Checkerboard
from conica.accuracy import projection_error
from conica.bow import target_basis, target_bent_points
from conica.calib.calibrate import calibrate_observations
from conica.calib.observations import Frame, Observations
from conica.calib.output import write_results
from conica.multiboard import MultiBoard
from conica.report import load_result
from conica.transforms import make_pose, transform

BOARD = Checkerboard(5, 4, 0.04)  # corners over 0.16 x 0.12 m
#: Per board (b_x, b_y), metres: different sizes and signs.
BOWS = np.array([[0.0015, -0.001], [-0.0012, 0.0008], [0.0005, 0.0011]])


def cube_corner() -> MultiBoard:
    """Three boards in the faces z = 0, y = 0 and x = 0 of a cube corner,
    4 cm off its edges, board k's +z along the face's inward normal."""
    rotations = [np.eye(3),  # board x, y -> target x, y; +z inwards
                 np.array([[0.0, 0, 1], [1, 0, 0], [0, 1, 0]]),  # board x, y -> target y, z; +z = target x
                 np.array([[0.0, 1, 0], [0, 0, 1], [1, 0, 0]])]  # board x, y -> target z, x; +z = target y
    offsets = [np.array([0.04, 0.04, 0.0]), np.array([0.0, 0.04, 0.04]), np.array([0.04, 0.0, 0.04])]
    return MultiBoard((BOARD,) * 3, np.array([make_pose(R, t) for R, t in zip(rotations, offsets)]))


def bent_by_hand(target: MultiBoard, bows: np.ndarray) -> np.ndarray:
    """Each board's corners raised along its own +z by mrcal's parabolas over
    its own span, b_x (1 - xr^2) + b_y (1 - yr^2), then put in the target frame."""
    out = []
    for (bx, by), T in zip(bows, target.poses):
        p = BOARD.points.copy()
        xr = (2 * p[:, 0] - 0.0 - 0.16) / 0.16
        yr = (2 * p[:, 1] - 0.0 - 0.12) / 0.12
        p[:, 2] = bx * (1 - xr ** 2) + by * (1 - yr ** 2)
        out.append(transform(T, p))
    return np.concatenate(out)


def look_at(eye: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """T_cam_target of a camera at ``eye`` (target frame) looking at ``centre``."""
    z = (centre - eye) / np.linalg.norm(centre - eye)
    x = np.cross([0.0, 0.0, 1.0], z)
    x /= np.linalg.norm(x)
    R_target_cam = np.column_stack([x, np.cross(z, x), z])
    return make_pose(R_target_cam.T, -R_target_cam.T @ eye)


def cube_observations(camera, points: np.ndarray, target: MultiBoard, seed: int, frames: int = 18,
                      hide_board: int = -1) -> Observations:
    """The corners ``points`` seen from cameras around the cube's diagonal,
    aimed off the corner so that it crosses the field; every corner that
    projects inside the image (none of ``hide_board``)."""
    rng = np.random.default_rng(seed)
    w, h = camera.size
    out = []
    for k in range(frames):
        eye = 0.55 * (np.array([1.0, 1.0, 1.0]) / np.sqrt(3) + rng.uniform(-0.35, 0.35, 3))
        centre = np.array([0.1, 0.1, 0.1]) + rng.uniform(-0.15, 0.15, 3)
        uv, ok = camera.project(transform(look_at(eye, centre), points))
        ok &= (uv[:, 0] > 5) & (uv[:, 0] < w - 6) & (uv[:, 1] > 5) & (uv[:, 1] < h - 6)
        if hide_board >= 0:
            ok &= target.board_of(target.ids) != hide_board
        if ok.sum() >= 30:
            out.append(Frame(f"frame{k:02d}", np.flatnonzero(ok), uv[ok]))
    return Observations(camera.size, target, out)


@pytest.fixture(scope="module")
def fisheye():
    return MODELS["eucm"].from_params([420.0, 420.0, 640.0, 400.0, 0.62, 1.1], size=(1280, 800))


def test_each_board_bows_over_its_own_span_along_its_own_normal():
    target = cube_corner()
    basis = target_basis(target)
    assert basis.shape == (3 * BOARD.num_points, 3, 2)
    # Board 1's corner (x, y) = (0.08, 0.04) of its 0.16 x 0.12 m grid: xr = 0, yr = -1/3,
    # so the columns are its normal, target +x, times 1 and 8/9.
    i = BOARD.num_points + 1 * 5 + 2
    np.testing.assert_allclose(BOARD.points[i - BOARD.num_points], [0.08, 0.04, 0.0])
    np.testing.assert_allclose(basis[i], [[1.0, 8 / 9], [0, 0], [0, 0]], atol=1e-15)
    # Board 2's, normal target +y: its corner (0, 0.12) is on two edges, (0.16, 0.08) on one.
    np.testing.assert_allclose(basis[2 * BOARD.num_points + 15], 0.0, atol=1e-15)
    np.testing.assert_allclose(basis[2 * BOARD.num_points + 14], [[0, 0], [0, 8 / 9], [0, 0]], atol=1e-15)
    np.testing.assert_allclose(target_bent_points(target, BOWS), bent_by_hand(target, BOWS), atol=1e-15)


def test_exact_corners_of_a_cube_corner_give_each_boards_bow_and_the_lens(fisheye):
    target = cube_corner()
    obs = cube_observations(fisheye, bent_by_hand(target, BOWS), target, seed=3)
    result = calibrate_observations(obs, "eucm")
    assert result.bow is not None and result.bow.shape == (3, 2), result.bow_held
    np.testing.assert_allclose(result.bow, BOWS, atol=1e-9)
    assert result.bow_covariance.shape == (3, 2, 2)
    error, _ = projection_error(fisheye, result.camera, max_angle=np.radians(60))
    flat = calibrate_observations(obs, "eucm", bow=False)
    flat_error, _ = projection_error(fisheye, flat.camera, max_angle=np.radians(60))
    assert flat.bow is None and error < 1e-6 and flat_error > 10 * error, (error, flat_error)
    assert result.bow_effect["median_px"] > 0.05


def test_a_board_the_views_do_not_see_is_held_flat_and_named(fisheye):
    target = cube_corner()
    obs = cube_observations(fisheye, bent_by_hand(target, BOWS * [[1], [1], [0]]), target, seed=4, hide_board=2)
    result = calibrate_observations(obs, "eucm")
    assert result.bow is not None
    np.testing.assert_allclose(result.bow[:2], BOWS[:2], atol=1e-9)
    assert np.isnan(result.bow[2]).all()
    assert list(result.boards_held) == [2] and "board 2" in result.bow_held, result.bow_held


def test_camera_yaml_lists_each_boards_bow_and_reads_back(fisheye, tmp_path):
    target = cube_corner()
    obs = cube_observations(fisheye, bent_by_hand(target, BOWS), target, seed=5)
    result = calibrate_observations(obs, "eucm")
    write_results(result, obs, tmp_path / "calib")
    doc = yaml.safe_load((tmp_path / "calib" / "camera.yaml").read_text())
    bows = doc["calibration"]["board_bow"]
    assert [b["board"] for b in bows] == [0, 1, 2]
    np.testing.assert_allclose([[b["b_x_m"], b["b_y_m"]] for b in bows], BOWS, atol=1e-9)
    assert all(len(b["stddev_m"]) == 2 for b in bows)
    assert "median_px" in doc["calibration"]["board_bow_projection_change_px"]
    back = load_result(tmp_path / "calib")
    np.testing.assert_allclose(back.bow, result.bow, rtol=1e-12)
    np.testing.assert_allclose(np.diagonal(back.bow_covariance, axis1=1, axis2=2),
                               np.diagonal(result.bow_covariance, axis1=1, axis2=2), rtol=1e-12)
    assert "board 2 (" in (tmp_path / "calib" / "report.html").read_text(encoding="utf-8")
