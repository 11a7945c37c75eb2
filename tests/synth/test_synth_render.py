"""The renderer against independent truth: OpenCV's corner detector on the
rendered images, colours and edges placed by hand, the image circle."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

import conica
from conica.synth import Appearance, Renderer, preset, render_board, sample_poses
from conica.transforms import transform

# Issue 4: detected corners lie "within a fraction of a pixel" of the truth;
# findChessboardCornersSB + cornerSubPix measured 0.06 px RMS on these
# presets, so 0.15 px leaves room without hiding a 0.5 px convention error.
DETECTION_RMS_TOLERANCE_PX = 0.15
DETECTION_FRAMES = 3
PLAIN = Appearance(blur_sigma=0, noise_sigma=0, vignetting=0, gradient=0, exposure=(1.0, 1.0))


def detected_corners(image: np.ndarray, board: conica.Checkerboard) -> np.ndarray:
    found, corners = cv2.findChessboardCornersSB(image, (board.cols, board.rows))
    assert found, "OpenCV did not find the board"
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 100, 1e-5)
    return cv2.cornerSubPix(image, corners.astype(np.float32), (5, 5), (-1, -1), criteria).reshape(-1, 2)


def nearest_distances(detected: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """Distance from each detection to its nearest true corner (so the test
    does not depend on the detector's corner order)."""
    return np.linalg.norm(detected[:, None, :] - truth[None, :, :], axis=2).min(axis=1)


@pytest.mark.parametrize("name", ["pinhole", "fisheye185"])
def test_detected_corners_match_the_truth(name, board):
    lens = preset(name)
    poses = sample_poses(lens.camera, board, DETECTION_FRAMES, rng=11, max_angle=lens.half_fov)
    renderer = Renderer(lens.camera, 3, lens.half_fov)
    distances = []
    for i, T in enumerate(poses):
        image = renderer.render(board, T, rng=i)
        truth, _ = lens.camera.project(transform(T, board.points))
        distances.append(nearest_distances(detected_corners(image, board), truth))
    rms = float(np.sqrt(np.mean(np.concatenate(distances) ** 2)))
    assert rms < DETECTION_RMS_TOLERANCE_PX


def front_parallel(x_shift: float, y_shift: float, depth: float) -> np.ndarray:
    T = np.array([1.0, 0.0, 0.0, 0.0, x_shift, y_shift, depth])
    return T


# A distortion-free pinhole and a board facing it at depth Z: board point
# (x, y) appears at u = u0 + f (x + tx) / Z, v = v0 + f (y + ty) / Z (eq. 1-2).
F, U0, V0, Z = 400.0, 159.5, 119.5, 0.5
PLAIN_PINHOLE = conica.Pinhole(fu=F, fv=F, u0=U0, v0=V0, k1=0, k2=0, p1=0, p2=0, k3=0, k4=0, k5=0, k6=0,
                               size=(320, 240))


def test_square_colours_follow_the_board_convention(board):
    # Corner 0 at pixel (100, 60): the square just outside it (towards -x, -y)
    # is black, its neighbours along x and y are white (conica.targets).
    tx, ty = (100 - U0) * Z / F, (60 - V0) * Z / F
    image = render_board(PLAIN_PINHOLE, board, front_parallel(tx, ty, Z), appearance=PLAIN)
    half_square_px = 0.5 * board.square * F / Z
    def level(du, dv):
        return image[int(round(60 + dv * half_square_px)), int(round(100 + du * half_square_px))]
    black, white = 255 * PLAIN.black, 255 * PLAIN.white
    assert abs(level(-1, -1) - black) <= 1  # rounding to 8 bits
    assert abs(level(+1, -1) - white) <= 1
    assert abs(level(-1, +1) - white) <= 1
    assert abs(level(+1, +1) - black) <= 1


def test_an_edge_is_anti_aliased_at_its_sub_pixel_position(board):
    # Put the edge between squares i = 0 and i = 1 (board x = 0) at u = 100.25:
    # pixel 100 spans [99.5, 100.5], so 3/4 of it shows the white square
    # (x < 0, with y in the first row: i + j odd) and 1/4 the black one.
    edge_u, row_v = 100.25, 80.0
    tx = (edge_u - U0) * Z / F
    ty = (row_v - 0.5 * board.square * F / Z - V0) * Z / F  # row_v in the middle of the first row
    image = render_board(PLAIN_PINHOLE, board, front_parallel(tx, ty, Z), supersample=3, appearance=PLAIN)
    white_fraction = (float(image[int(row_v), 100]) / 255 - PLAIN.black) / (PLAIN.white - PLAIN.black)
    # 9 sub-pixels with 9 different offsets across: the fraction is resolved
    # to 1/9 (half of it either way), plus rounding to 8 bits.
    tolerance = 0.5 / 9 + 0.5 / (255 * (PLAIN.white - PLAIN.black))
    assert abs(white_fraction - 0.75) <= tolerance
    assert abs(image[int(row_v), 98] - 255 * PLAIN.white) <= 1
    assert abs(image[int(row_v), 102] - 255 * PLAIN.black) <= 1


def test_outside_the_image_circle_is_black(small_fisheye, board):
    cam = small_fisheye.camera
    T = sample_poses(cam, board, 1, rng=3, max_angle=small_fisheye.half_fov)[0]
    image = render_board(cam, board, T, max_angle=small_fisheye.half_fov, rng=5)
    w, h = cam.size
    u, v = np.meshgrid(np.arange(w), np.arange(h))
    rays, valid = cam.unproject(np.stack([u, v], axis=-1).astype(float))
    with np.errstate(invalid="ignore"):
        angle = np.degrees(np.arccos(np.clip(rays[..., 2], -1, 1)))
    # One pixel is at most ~0.6 deg here; 2 deg keeps clear of the anti-aliased rim.
    outside = ~valid | (angle > 92.5 + 2)
    inside = valid & (angle < 92.5 - 2)
    assert outside.any() and (image[outside] == 0).all()
    assert (image[inside] > 0).all()


def test_the_same_seed_gives_the_same_image(small_fisheye, board):
    cam, fov = small_fisheye.camera, small_fisheye.half_fov
    T = sample_poses(cam, board, 1, rng=3, max_angle=fov)[0]
    renderer = Renderer(cam, 2, fov)
    first = renderer.render(board, T, rng=np.random.default_rng(42))
    again = render_board(cam, board, T, supersample=2, max_angle=fov, rng=np.random.default_rng(42))
    other = renderer.render(board, T, rng=np.random.default_rng(43))
    assert first.dtype == np.uint8 and first.shape == (cam.size[1], cam.size[0])
    assert np.array_equal(first, again)
    assert not np.array_equal(first, other)


def test_noise_has_the_requested_spread(board):
    # A uniform grey wall (the board far off to the side): what varies is the noise.
    look = Appearance(blur_sigma=0, noise_sigma=2.0, vignetting=0, gradient=0, exposure=(1.0, 1.0))
    image = render_board(PLAIN_PINHOLE, board, front_parallel(50.0, 0.0, 1.0), rng=1, appearance=look)
    assert abs(image.astype(float).std() - 2.0) < 0.1  # 76800 samples: the std's own spread is ~0.005


def test_a_bad_pose_is_refused(board):
    with pytest.raises(ValueError, match="finite pose"):
        render_board(PLAIN_PINHOLE, board, np.eye(3))
    with pytest.raises(ValueError, match="supersample"):
        Renderer(PLAIN_PINHOLE, supersample=0)


def test_the_image_circle_angle_is_honoured(small_fisheye, board):
    # A narrower circle darkens more of the image.
    cam = small_fisheye.camera
    T = sample_poses(cam, board, 1, rng=3, max_angle=math.radians(70))[0]
    wide = render_board(cam, board, T, max_angle=small_fisheye.half_fov, rng=1)
    narrow = render_board(cam, board, T, max_angle=math.radians(70), rng=1)
    assert (narrow == 0).sum() > (wide == 0).sum()
