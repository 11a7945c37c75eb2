"""Poses for coded boards (AprilGrid, ChArUco), drawn for a checkerboard in their place.

:func:`conica.synth.sample_poses` places checkerboards. A coded board is
placed by a *proxy*: a checkerboard in the board's plane, printed side on
the same side, whose inner corners span the board's corners (``partial``
False) or only the middle ``PARTIAL_FRACTION`` of them, so that the rest of
the board may leave the image or the image circle (partial views, which a
coded board survives). ``T_cam_board = T_cam_proxy T_proxy_board``.

Kalibr's AprilGrid frame has y up the printed board and z towards the
viewer, a checkerboard's y down and z away from it (conica.targets), so
``T_proxy_board`` turns by half a turn about x; OpenCV's ChArUco frame is a
checkerboard's already.

A multi-board target (:class:`conica.multiboard.MultiBoard`) is placed by a
proxy facing the way its boards' printed faces face on average, centred on
its points and spanning them as seen along that direction (or the middle
``PARTIAL_FRACTION`` of them), with ``MULTIBOARD_PROXY_CORNERS`` corners
along the longer side.
"""

from __future__ import annotations

from typing import Tuple

import numpy as np

from ..multiboard import MultiBoard
from ..tag_boards import AprilGrid, Charuco
from ..targets import Checkerboard
from ..transforms import make_pose, pose_rotation

__all__ = ["pose_proxy", "PARTIAL_FRACTION"]

#: The share of a board's extent (per side) its proxy spans for partial views.
PARTIAL_FRACTION = 0.5
#: A multi-board target's proxy corners along the longer side of its extent.
MULTIBOARD_PROXY_CORNERS = 6


def pose_proxy(board, partial: bool = False) -> Tuple[Checkerboard, np.ndarray]:
    """The proxy checkerboard of ``board`` and ``T_proxy_board`` (module text)."""
    if isinstance(board, Checkerboard):
        return board, make_pose(np.eye(3), np.zeros(3))
    if isinstance(board, MultiBoard):
        return _multiboard_proxy(board, partial)
    pts = board.points[:, :2]
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    if isinstance(board, AprilGrid):
        cols, rows, flip = 2 * board.tag_cols, 2 * board.tag_rows, True
    elif isinstance(board, Charuco):
        cols, rows, flip = board.squares_x - 1, board.squares_y - 1, False
    else:
        raise ValueError(f"no proxy checkerboard for a {board.kind} target")
    extent = hi - lo
    if partial:
        cols, rows = max(2, int(round(cols * PARTIAL_FRACTION))), max(2, int(round(rows * PARTIAL_FRACTION)))
    square = float(min(extent[0] / (cols - 1) if not partial else extent[0] * PARTIAL_FRACTION / (cols - 1),
                       extent[1] / (rows - 1) if not partial else extent[1] * PARTIAL_FRACTION / (rows - 1)))
    proxy = Checkerboard(cols, rows, square)
    span = np.array([(cols - 1) * square, (rows - 1) * square])
    offset = (lo + hi) / 2 - span / 2  # the proxy's corner 0, in the board's (x, y)
    if flip:
        # board (x, y, z) -> proxy (x - ox, (hi_y + lo_y - y) - oy, -z): a half turn about x.
        return proxy, make_pose(np.diag([1.0, -1.0, -1.0]), np.array([-offset[0], lo[1] + hi[1] - offset[1], 0.0]))
    return proxy, make_pose(np.eye(3), np.array([-offset[0], -offset[1], 0.0]))


def _multiboard_proxy(target: MultiBoard, partial: bool) -> Tuple[Checkerboard, np.ndarray]:
    """The proxy of a multi-board target and ``T_proxy_target`` (module text)."""
    faces = []
    for board, T in zip(target.boards, target.poses):
        if not hasattr(board, "pattern"):
            raise ValueError(f"a multi-board target of {board.name} is not rendered: only checkerboards, "
                             "AprilGrids and ChArUco boards have a printed pattern")
        faces.append(pose_rotation(T)[:, 2] * (1.0 if board.pattern().y_up else -1.0))
    towards_viewer = np.sum(faces, axis=0)
    if np.linalg.norm(towards_viewer) < 1e-6:
        raise ValueError("a multi-board target whose boards face opposite ways has no side to be seen from")
    z = -towards_viewer / np.linalg.norm(towards_viewer)  # a checkerboard's z points away from the viewer
    helper = np.eye(3)[np.argmin(np.abs(z))]
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    R_target_proxy = np.column_stack([x, np.cross(z, x), z])
    points = target.points
    centre = points.mean(axis=0)
    xy = (points - centre) @ R_target_proxy[:, :2]
    extent = (xy.max(axis=0) - xy.min(axis=0)) * (PARTIAL_FRACTION if partial else 1.0)
    square = float(extent.max() / (MULTIBOARD_PROXY_CORNERS - 1))
    cols, rows = (np.maximum(2, np.round(extent / square).astype(int) + 1))
    proxy = Checkerboard(int(cols), int(rows), square)
    origin = centre + R_target_proxy[:, :2] @ ((xy.max(axis=0) + xy.min(axis=0)) / 2
                                              - np.array([cols - 1, rows - 1]) * square / 2)
    return proxy, make_pose(R_target_proxy.T, -R_target_proxy.T @ origin)
