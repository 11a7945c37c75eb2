"""Checkerboard images rendered through a known camera, for detector tests.

Each pixel is split into ``supersample`` x ``supersample`` sub-pixels; each
sub-pixel's ray is unprojected, intersected with the board plane and given
the board's colour there (``Checkerboard.is_black``; a white margin of one
square around the pattern, mid-gray beyond it and behind the camera). The
pixel is the mean of its sub-pixels, so edges are anti-aliased as a lens
would blur them.
"""

from __future__ import annotations

import numpy as np
from calib_synthetic import axis_angle

import conica
from conica import Checkerboard
from conica.transforms import quaternion_from_rotation, rotation_from_quaternion, transform

WHITE, BLACK, BACKGROUND = 235.0, 20.0, 128.0


def render(camera, board: Checkerboard, pose: np.ndarray, supersample: int = 3) -> np.ndarray:
    """The 8-bit gray image of ``board`` at ``pose`` (T_cam_board, qw..tz)."""
    w, h = camera.size
    offsets = (np.arange(supersample) + 0.5) / supersample - 0.5
    u = (np.arange(w)[:, None] + offsets[None, :]).ravel()
    v = (np.arange(h)[:, None] + offsets[None, :]).ravel()
    uu, vv = np.meshgrid(u, v)
    rays, ok = camera.unproject(np.stack([uu, vv], axis=-1))
    R = rotation_from_quaternion(pose[:4])
    t = pose[4:]
    # Ray lambda * r hits the board plane where (R^T (lambda r - t))_z = 0.
    r_board = rays @ R  # R^T r for each ray
    origin = R.T @ (-t)
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = -origin[2] / r_board[..., 2]
    hit = ok & (lam > 0)
    x = origin[0] + lam * r_board[..., 0]
    y = origin[1] + lam * r_board[..., 1]
    s = board.square
    on_margin = (x > -2 * s) & (x < (board.cols + 1) * s) & (y > -2 * s) & (y < (board.rows + 1) * s)
    value = np.where(hit & on_margin, WHITE, BACKGROUND)
    value = np.where(hit & board.is_black(x, y), BLACK, value)
    value = value.reshape(h, supersample, w, supersample).mean(axis=(1, 3))
    return np.clip(np.rint(value), 0, 255).astype(np.uint8)


#: A small camera for images that only need a detectable board.
SMALL_PINHOLE = conica.Pinhole(fu=330.0, fv=330.0, u0=191.0, v0=144.0, k1=-0.05, k2=0, p1=0, p2=0, k3=0, k4=0, k5=0,
                               k6=0, size=(384, 288))


def small_board_image(board: Checkerboard, tilt_deg: float, distance: float = 0.55):
    """``(true corners, image)`` of ``board`` 0.55 m in front of SMALL_PINHOLE,
    tilted by ``tilt_deg``, lightly blurred."""
    import cv2

    R = axis_angle([1.0, 0.2, 0.0], np.radians(tilt_deg))
    pose = np.concatenate([quaternion_from_rotation(R), np.array([0, 0, distance]) - R @ board.points.mean(axis=0)])
    truth, _ = SMALL_PINHOLE.project(transform(pose, board.points))
    return truth, cv2.GaussianBlur(render(SMALL_PINHOLE, board, pose, supersample=4), (0, 0), 0.6)
