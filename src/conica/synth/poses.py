"""Board poses that cover a camera's field of view, for synthetic captures.

Each pose is built from a direction and a few angles:

1. the pixel where the board centre appears, chosen by best-candidate
   sampling (of a few uniform candidates over the usable image, the one
   farthest from the centres chosen so far), so that a set of poses spreads
   over the whole field of view; a board aimed so near the border that it
   does not fit is pulled towards the principal point until it does, so the
   border itself is covered;
2. the board faces that direction, then turns away from it by a tilt of up
   to ``max_tilt_deg`` about a random axis, and rolls about its normal by up
   to ``max_roll_deg``;
3. its distance makes the board span a random fraction ``size_range`` of the
   image's shorter side (farther where it does not fit otherwise).

A pose is kept only if :func:`pose_problem` finds nothing wrong: the camera
sees the printed side, every inner corner projects validly inside the image
and the lens's image circle with a margin, the whole pattern and half a
square of its white margin lie inside them, and the squares are large enough
to detect.
"""

from __future__ import annotations

from typing import List, Optional

import numpy as np

from ..fov import max_ray_angle
from ..models import CameraModel
from ..targets import Checkerboard
from ..transforms import POSE_SIZE, make_pose, pose_rotation, rotation_from_rotvec, transform
from .render import RandomLike, as_generator

__all__ = ["sample_poses", "pose_problem", "PoseLimits"]

_CANDIDATES = 4  # best-candidate sampling: candidates drawn per pose
_ATTEMPTS_PER_POSE = 50
# A board that does not fit is pulled towards the principal point by these
# fractions of its offset (so that boards aimed near the border end up
# touching it), then tried again this much farther away. Pulling first keeps
# boards large, which a narrow lens needs to pin down its focal length.
_PULLS = (0.0, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5)
_DISTANCE_FACTORS = (1.0, 1.3, 1.7)


class PoseLimits:
    """What a usable pose must satisfy (see :func:`pose_problem`).

    margin_px: corners stay this far inside the image border (default 2 % of
        the shorter side, at least 8 px).
    max_angle: the lens's image circle, radians (default: the model's limit).
    angle_margin_deg: corners stay this far inside the image circle.
    min_square_px: the shortest distance between neighbouring corners.
    max_view_deg: the largest angle between the board's normal and the line
        of sight to a corner (a board seen edge-on cannot be detected).
    quiet_zone_squares: how much of the white margin around the pattern must
        be inside the image and the image circle, in squares (a detector
        needs white around the outer black squares).
    """

    def __init__(self, camera: CameraModel, *, margin_px: Optional[float] = None, max_angle: Optional[float] = None,
                 angle_margin_deg: float = 3.0, min_square_px: float = 10.0, max_view_deg: float = 75.0,
                 quiet_zone_squares: float = 0.5) -> None:
        if camera.size is None:
            raise ValueError("sample_poses: the camera needs an image size")
        w, h = camera.size
        self.margin_px = max(8.0, 0.02 * min(w, h)) if margin_px is None else float(margin_px)
        model_limit = max_ray_angle(camera)
        self.max_angle = model_limit if max_angle is None else min(float(max_angle), model_limit)
        self.corner_angle = self.max_angle - np.radians(angle_margin_deg)
        self.min_square_px = float(min_square_px)
        self.max_view = np.radians(max_view_deg)
        self.quiet_zone_squares = float(quiet_zone_squares)


def _outline(board: Checkerboard, beyond_squares: float, per_square: int = 4) -> np.ndarray:
    """Points along a rectangle ``beyond_squares`` squares outside the
    pattern's outer edge, board frame."""
    s = board.square
    lo = -(1 + beyond_squares) * s
    xs = np.linspace(lo, (board.cols + beyond_squares) * s, (board.cols + 2) * per_square + 1)
    ys = np.linspace(lo, (board.rows + beyond_squares) * s, (board.rows + 2) * per_square + 1)
    edges = [np.stack([xs, np.full_like(xs, ys[0])], 1), np.stack([xs, np.full_like(xs, ys[-1])], 1),
             np.stack([np.full_like(ys, xs[0]), ys], 1), np.stack([np.full_like(ys, xs[-1]), ys], 1)]
    xy = np.concatenate(edges)
    return np.concatenate([xy, np.zeros((len(xy), 1))], axis=1)


def pose_problem(camera: CameraModel, board: Checkerboard, T_cam_board: np.ndarray,
                 limits: PoseLimits) -> Optional[str]:
    """What makes ``T_cam_board`` unusable for a synthetic capture, or None."""
    R, t = pose_rotation(T_cam_board), T_cam_board[4:]
    if (-R.T @ t)[2] >= 0:
        return "the camera sees the back of the board"
    w, h = camera.size
    m = limits.margin_px
    quiet_zone = _outline(board, limits.quiet_zone_squares)
    for what, points, margin in (("a corner", board.points, m), ("the pattern's white margin", quiet_zone, 0.0)):
        X = transform(T_cam_board, points)
        uv, valid = camera.project(X)
        if not valid.all():
            return f"{what} does not project validly"
        if ((uv < -0.5 + margin) | (uv > np.array([w, h]) - 0.5 - margin)).any():
            return f"{what} is outside the image (margin {margin:.0f} px)"
        angle = np.arccos(np.clip(X[:, 2] / np.linalg.norm(X, axis=1), -1.0, 1.0))
        limit = limits.corner_angle if margin > 0 else limits.max_angle
        if (angle > limit).any():
            return f"{what} is outside the image circle"
        view = np.arccos(np.clip((X @ R[:, 2]) / np.linalg.norm(X, axis=1), -1.0, 1.0))
        if (view > limits.max_view).any():
            return f"{what} is seen too obliquely"
    corners_uv, _ = camera.project(transform(T_cam_board, board.points))
    grid = corners_uv.reshape(board.rows, board.cols, 2)
    steps = np.concatenate([np.linalg.norm(np.diff(grid, axis=0), axis=2).ravel(),
                            np.linalg.norm(np.diff(grid, axis=1), axis=2).ravel()])
    if steps.min() < limits.min_square_px:
        return f"squares are smaller than {limits.min_square_px:.0f} px"
    return None


def _facing(direction: np.ndarray) -> np.ndarray:
    """The smallest rotation taking the optical axis e_z to ``direction``."""
    axis = np.cross([0.0, 0.0, 1.0], direction)
    sin_angle = np.linalg.norm(axis)
    angle = np.arctan2(sin_angle, direction[2])
    if sin_angle < 1e-12:
        return np.eye(3) if direction[2] > 0 else rotation_from_rotvec(np.array([np.pi, 0.0, 0.0]))
    return rotation_from_rotvec(axis / sin_angle * angle)


def _pixel_extent(camera: CameraModel, board: Checkerboard, T: np.ndarray) -> float:
    """The longer diagonal, in pixels, of the pattern's outer corners."""
    s = board.square
    outer = np.array([[-s, -s, 0], [board.cols * s, -s, 0], [board.cols * s, board.rows * s, 0],
                      [-s, board.rows * s, 0]])
    uv, valid = camera.project(transform(T, outer))
    if not valid.all():
        return np.nan
    return float(max(np.linalg.norm(uv[0] - uv[2]), np.linalg.norm(uv[1] - uv[3])))


class _CentreSampler:
    """Best-candidate sampling of board-centre pixels over the usable image."""

    def __init__(self, camera: CameraModel, limits: PoseLimits, rng: np.random.Generator) -> None:
        self.camera, self.limits, self.rng = camera, limits, rng
        self.chosen: List[np.ndarray] = []

    def _usable(self, uv: np.ndarray) -> np.ndarray:
        rays, valid = self.camera.unproject(uv)
        with np.errstate(invalid="ignore"):
            return valid & (rays[:, 2] >= np.cos(self.limits.corner_angle))

    def candidates(self) -> np.ndarray:
        w, h = self.camera.size
        m = self.limits.margin_px
        found = np.empty((0, 2))
        while len(found) < _CANDIDATES:
            uv = self.rng.uniform([m, m], [w - 1 - m, h - 1 - m], size=(4 * _CANDIDATES, 2))
            found = np.concatenate([found, uv[self._usable(uv)]])
        found = found[:_CANDIDATES]
        if not self.chosen:
            return found
        gap = np.linalg.norm(found[:, None, :] - np.array(self.chosen)[None], axis=2).min(axis=1)
        return found[np.argsort(-gap)]  # the farthest from the chosen ones first


def sample_poses(camera: CameraModel, board: Checkerboard, n: int, rng: RandomLike = None, *,
                 max_angle: Optional[float] = None, max_tilt_deg: float = 50.0, max_roll_deg: float = 30.0,
                 size_range=(0.4, 0.8), **limits) -> np.ndarray:
    """``n`` poses ``T_cam_board`` (an ``(n, 7)`` array, :mod:`conica.transforms`) that spread the
    board over ``camera``'s field of view; see the module docstring.

    ``max_angle`` is the lens's image circle (radians; default: the model's
    limit); the other keywords are those of :class:`PoseLimits`. The same
    generator state gives the same poses. Raises RuntimeError when the
    limits leave no room for the board.
    """
    gen = as_generator(rng)
    lim = PoseLimits(camera, max_angle=max_angle, **limits)
    sampler = _CentreSampler(camera, lim, gen)
    shorter_side = min(camera.size)
    principal = np.asarray(camera.params[2:4], dtype=np.float64)
    poses: List[np.ndarray] = []
    attempts = 0
    problem = ""
    while len(poses) < n:
        for aim_uv in sampler.candidates():
            attempts += 1
            if attempts > _ATTEMPTS_PER_POSE * n:
                raise RuntimeError(f"sample_poses: found only {len(poses)} of {n} usable poses for a "
                                   f"{board.cols} x {board.rows} board in a {camera.size[0]} x {camera.size[1]} "
                                   f"image; the last one failed because {problem}")
            draw = _PoseDraw(gen, max_tilt_deg, max_roll_deg, gen.uniform(*size_range) * shorter_side)
            T, problem = draw.fit(camera, board, aim_uv, principal, lim)
            if T is not None:
                poses.append(T)
                sampler.chosen.append(aim_uv)
                break
    return np.array(poses).reshape(-1, POSE_SIZE)


class _PoseDraw:
    """The random part of a pose: tilt (its axis and angle), roll, size."""

    def __init__(self, rng: np.random.Generator, max_tilt_deg: float, max_roll_deg: float, extent_px: float) -> None:
        self.tilt_azimuth = rng.uniform(0, 2 * np.pi)
        self.tilt = np.radians(rng.uniform(0, max_tilt_deg))
        self.roll = np.radians(rng.uniform(-max_roll_deg, max_roll_deg))
        self.extent_px = extent_px

    def fit(self, camera: CameraModel, board: Checkerboard, aim_uv: np.ndarray, principal: np.ndarray,
            limits: PoseLimits):
        """The first pose of this draw, aimed at ``aim_uv`` or pulled towards
        ``principal``, then farther, that :func:`pose_problem` accepts, and
        None and the last problem where none is."""
        problem = "the board does not project"
        for factor in _DISTANCE_FACTORS:
            for pull in _PULLS:
                T = self.pose(camera, board, principal + (1 - pull) * (aim_uv - principal), factor)
                if T is None:
                    continue
                problem = pose_problem(camera, board, T, limits)
                if problem is None:
                    return T, None
        return None, problem

    def pose(self, camera: CameraModel, board: Checkerboard, centre_uv: np.ndarray,
             distance_factor: float) -> Optional[np.ndarray]:
        """The pose whose board centre is seen at ``centre_uv``, at
        ``distance_factor`` times the distance where it spans ``extent_px``."""
        ray, valid = camera.unproject(centre_uv)
        if not valid:
            return None
        facing = _facing(ray)
        tilt_axis = facing @ np.array([np.cos(self.tilt_azimuth), np.sin(self.tilt_azimuth), 0.0])  # normal to ray
        R = rotation_from_rotvec(tilt_axis * self.tilt) @ facing @ rotation_from_rotvec(np.array([0.0, 0.0, self.roll]))
        centre_b = np.array([(board.cols - 1) / 2 * board.square, (board.rows - 1) / 2 * board.square, 0.0])
        # The board centre 1 m along the ray.
        extent_at_1m = _pixel_extent(camera, board, make_pose(R, ray - R @ centre_b))
        if not np.isfinite(extent_at_1m) or extent_at_1m <= 0:
            return None
        return make_pose(R, ray * (distance_factor * extent_at_1m / self.extent_px) - R @ centre_b)
