"""Renders a checkerboard as a camera sees it, with known truth, for the
rectification tests: each pixel's ray (by the camera's unprojection) is
intersected with the board plane and coloured by the board's pattern,
averaged over a grid of sub-pixel samples."""

from __future__ import annotations

import numpy as np

import conica


def look_at_pose(direction, distance: float, board: conica.Checkerboard, roll: float = 0.0):
    """T_cam_board (R, t) of a board whose centre is at ``distance`` along
    ``direction`` and which faces the camera (board z pointing away from it)."""
    z = np.asarray(direction, dtype=np.float64)
    z = z / np.linalg.norm(z)
    helper = np.array([0.0, 1.0, 0.0]) if abs(z[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    c, s = np.cos(roll), np.sin(roll)
    R = np.column_stack([c * x + s * y, -s * x + c * y, z])
    centre = np.array([(board.cols - 1) * board.square / 2, (board.rows - 1) * board.square / 2, 0.0])
    t = distance * z - R @ centre
    return R, t


def render_board(camera: conica.CameraModel, board: conica.Checkerboard, R, t, supersample: int = 3) -> np.ndarray:
    """8-bit grey image: black and white squares, grey (128) off the board."""
    w, h = camera.size
    offsets = (np.arange(supersample) + 0.5) / supersample - 0.5
    total = np.zeros((h, w))
    u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
    normal, d = R[:, 2], R[:, 2] @ t  # board plane: normal . X = d in the camera frame
    for du in offsets:
        for dv in offsets:
            rays, valid = camera.unproject(np.stack([u + du, v + dv], axis=-1))
            along = rays @ normal
            hit = valid & (along * d > 0)
            depth = np.where(hit, d / np.where(hit, along, 1.0), 0.0)
            X_board = (rays * depth[..., None] - t) @ R  # R^T (X - t)
            on_board = hit & (X_board[..., 0] > -board.square) & (X_board[..., 0] < board.cols * board.square) \
                & (X_board[..., 1] > -board.square) & (X_board[..., 1] < board.rows * board.square)
            black = board.is_black(X_board[..., 0], X_board[..., 1])
            total += np.where(on_board & black, 0.0, np.where(hit, 255.0, 128.0))
    return np.round(total / supersample ** 2).astype(np.uint8)


def row_and_column_rms(corners: np.ndarray, cols: int, rows: int) -> np.ndarray:
    """For each row and each column of a detected board (corners in OpenCV's
    row-by-row order), the RMS distance of its corners to their best-fit
    line (total least squares), in pixels."""
    grid = np.asarray(corners, dtype=np.float64).reshape(rows, cols, 2)
    out = []
    for line in list(grid) + list(grid.transpose(1, 0, 2)):
        centred = line - line.mean(0)
        normal = np.linalg.svd(centred)[2][1]
        out.append(np.sqrt(np.mean((centred @ normal) ** 2)))
    return np.array(out)


def detect_board(image: np.ndarray, board: conica.Checkerboard):
    """Corners (cols * rows, 2) found by cv2.findChessboardCornersSB, or None."""
    import cv2

    ok, corners = cv2.findChessboardCornersSB(image, (board.cols, board.rows), flags=cv2.CALIB_CB_NORMALIZE_IMAGE)
    return corners.reshape(-1, 2).astype(np.float64) if ok else None
