"""Rendering a board (checkerboard, AprilGrid, ChArUco) through a camera model, by ray casting.

Each pixel (its centre at integer coordinates, docs/conventions.md) is split
into ``supersample x supersample`` sub-pixels, one in each cell of an s x s
split of the pixel, staggered so that no two share an offset along either
axis (:func:`subpixel_offsets`). Every sub-pixel is unprojected through the true model in one batch call, its
ray meets the board plane, and the board's colour there
(the board's ``pattern``: a table of black and white cells with a white
margin around the pattern, a mid-grey background beyond) is averaged over the pixel: a box
filter, so edges are anti-aliased. Then, per image: a small Gaussian blur
(optics and sensor), vignetting (darker towards the edge of the field), a
brightness gradient in a random direction (uneven light), Gaussian noise,
and black wherever the lens lights no ray (outside the image circle).

A multi-board target is rendered board by board into one depth buffer:
each sub-pixel shows the nearest board its ray meets, and a board seen from
behind its unprinted back (:func:`faces_camera`); :func:`seen_points` says
which of its corners the camera sees, for the truth.

The rays do not depend on the board or its pose, so a :class:`Renderer`
unprojects once and renders any number of frames from them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Union

import cv2
import numpy as np

from ..bow import bow_height, bow_rows
from ..models import CameraModel
from ..multiboard import MultiBoard
from ..targets import Checkerboard
from ..transforms import POSE_SIZE, compose, pose_rotation, transform

__all__ = ["Appearance", "Renderer", "faces_camera", "render_board", "seen_points"]

RandomLike = Union[None, int, np.random.Generator]


@dataclass(frozen=True)
class Appearance:
    """How a rendered image looks. Levels are fractions of full scale (255)."""

    black: float = 0.10  #: level of the black squares
    white: float = 0.85  #: level of the white squares and the margin
    background: float = 0.45  #: level of everything off the board
    margin_squares: int = 1  #: width of the white margin around the pattern, in squares (AprilGrid: tags)
    blur_sigma: float = 0.7  #: Gaussian blur, pixels (0: none)
    noise_sigma: float = 1.5  #: Gaussian noise, grey levels (0: none)
    vignetting: float = 0.3  #: fraction of brightness lost at the largest ray angle in the image
    gradient: float = 0.15  #: largest fraction of brightness gained or lost across the image (uneven light)
    exposure: tuple = (0.85, 1.0)  #: range of a random per-image brightness factor


_MISS = -1.0e4  # a lookup position far outside any square table: the background


def faces_camera(board, T_cam_board: np.ndarray) -> bool:
    """Whether the camera sees the printed face of the planar ``board`` at
    ``T_cam_board``: the face is on the board's -z side (a checkerboard,
    ChArUco) or +z side (Kalibr's AprilGrid, whose y runs up the print)."""
    face = pose_rotation(T_cam_board)[:, 2] * (1.0 if board.pattern().y_up else -1.0)
    return bool(face @ -np.asarray(T_cam_board[4:], dtype=np.float64) > 0)


def seen_points(target: MultiBoard, T_cam_target: np.ndarray, margin_squares: int) -> np.ndarray:
    """``(N,)``: which points of a multi-board target the camera sees at
    ``T_cam_target``: on a board that faces it (:func:`faces_camera`), and
    with no board (its pattern and white margin of ``margin_squares``, as
    rendered) on the ray in front of them."""
    X = transform(T_cam_target, target.points)
    distance = np.linalg.norm(X, axis=1)
    rays = X / distance[:, None]
    seen = np.ones(target.num_points, dtype=bool)
    for k, (board, T) in enumerate(zip(target.boards, target.poses)):
        T_cam_board = compose(T_cam_target, T)
        if not faces_camera(board, T_cam_board):
            seen[target.offsets[k]:target.offsets[k + 1]] = False
        R, t = pose_rotation(T_cam_board), T_cam_board[4:]
        pattern = board.pattern(margin_squares)
        rows, cols = pattern.black.shape
        with np.errstate(divide="ignore", invalid="ignore"):
            depth = (R[:, 2] @ t) / (rays @ R[:, 2])
            p = (depth[:, None] * rays - t) @ R  # the hits in the board's frame
            on_board = (p[:, 0] >= pattern.x0) & (p[:, 0] <= pattern.x0 + cols * pattern.cell) \
                & (p[:, 1] >= pattern.y0) & (p[:, 1] <= pattern.y0 + rows * pattern.cell)
            seen &= ~(on_board & (depth > 0) & (depth < distance * (1 - 1e-9)))
    return seen


def subpixel_offsets(s: int):
    """Offsets from the pixel centre of its ``s x s`` sub-pixels, as two
    ``(s, s)`` arrays indexed [row b, column a]: sub-pixel (a, b) sits in cell
    (a, b) of an s x s split of the pixel, at (a + (b + 0.5) / s) / s - 0.5
    across and (b + (a + 0.5) / s) / s - 0.5 down. So the s^2 sub-pixels take
    s^2 different offsets along each axis ("n-rooks" sampling) and a straight
    edge is resolved to 1 / s^2 of a pixel instead of the 1 / s of a plain grid."""
    a, b = np.meshgrid(np.arange(s), np.arange(s))
    return (a + (b + 0.5) / s) / s - 0.5, (b + (a + 0.5) / s) / s - 0.5


def as_generator(rng: RandomLike) -> np.random.Generator:
    """``rng`` itself, or a new generator seeded with it (None: seed 0)."""
    if isinstance(rng, np.random.Generator):
        return rng
    return np.random.default_rng(0 if rng is None else rng)


class Renderer:
    """Renders boards through one camera, reusing the sub-pixel rays.

    Parameters
    ----------
    camera : CameraModel
        The true model, with an image size.
    supersample : int
        Sub-pixels per pixel along each axis.
    max_angle : float, optional
        The lens's image circle: rays further than this from the optical
        axis (radians) stay black. None: every ray the model unprojects.
    """

    def __init__(self, camera: CameraModel, supersample: int = 3, max_angle: Optional[float] = None) -> None:
        if camera.size is None:
            raise ValueError("render: the camera needs an image size")
        if int(supersample) != supersample or supersample < 1:
            raise ValueError(f"supersample must be a whole number >= 1, got {supersample}")
        self.camera = camera
        self.supersample = s = int(supersample)
        w, h = camera.size
        self._fine_shape = (h * s, w * s)
        fine_uv = np.empty((h, s, w, s, 2))
        du, dv = subpixel_offsets(s)
        fine_uv[..., 0] = np.arange(w)[None, None, :, None] + du[None, :, None, :]
        fine_uv[..., 1] = np.arange(h)[:, None, None, None] + dv[None, :, None, :]
        rays, lit = camera.unproject(fine_uv.reshape(-1, 2))  # NaN where there is no ray
        del fine_uv
        self._rays_t = np.ascontiguousarray(rays.T, dtype=np.float32)
        del rays
        z = self._rays_t[2]
        if max_angle is not None:
            with np.errstate(invalid="ignore"):
                lit &= z >= np.cos(max_angle)
        self._lit = lit.astype(np.float32).reshape(self._fine_shape)
        lit_fraction = self._box_average(self._lit)
        self._any_light = lit_fraction > 0
        z_lit = self._box_average(np.where(lit, z, np.float32(0)).reshape(self._fine_shape))
        with np.errstate(invalid="ignore", divide="ignore"):
            angle = np.arccos(np.clip(z_lit / lit_fraction, -1.0, 1.0))  # of the lit part of each pixel
        angle[~self._any_light] = 0.0
        widest = float(angle.max()) or 1.0
        self._angle_fraction_sq = (angle / np.float32(widest)) ** 2
        v, u = np.mgrid[0:h, 0:w].astype(np.float32)
        half_diagonal = 0.5 * float(np.hypot(w, h))
        self._u_rel = (u - (w - 1) / 2) / half_diagonal
        self._v_rel = (v - (h - 1) / 2) / half_diagonal
        # Work buffers for board_levels, kept so that no frame pays for new pages.
        self._axes = np.empty_like(self._rays_t)
        self._hit = np.empty(self._rays_t.shape[1], dtype=bool)
        self._levels = np.empty(self._fine_shape, dtype=np.float32)

    def _box_average(self, fine: np.ndarray) -> np.ndarray:
        """The mean of every pixel's s x s sub-pixels, ``(h, w)``."""
        return cv2.resize(fine, self.camera.size, interpolation=cv2.INTER_AREA)

    def board_levels(self, board: Checkerboard, T_cam_board: np.ndarray, appearance: Appearance,
                     bow: Optional[np.ndarray] = None) -> np.ndarray:
        """The anti-aliased scene, ``(h, w)`` float32 in [0, 1], before blur,
        light and noise; 0 where the lens lights no ray. ``bow`` (b_x, b_y,
        metres) bends a planar board (:mod:`conica.bow`); ``(K, 2)`` bends
        each board of a multi-board target (a ``(2,)`` bow bends each alike)."""
        T = np.asarray(T_cam_board, dtype=np.float64)
        if T.shape != (POSE_SIZE,) or not np.isfinite(T).all():
            raise ValueError(f"T_cam_board must be a finite pose (qw qx qy qz tx ty tz), got shape {T.shape}")
        if isinstance(board, MultiBoard):
            self._target_levels(board, T, appearance, bow)
        else:
            self._plane_levels(board, pose_rotation(T), T[4:], appearance, bow, self._levels,
                               float(appearance.background))
        self._levels *= self._lit
        return self._box_average(self._levels)

    def _plane_levels(self, board, R, t, appearance: Appearance, bow, out: np.ndarray, off_board: float):
        """Fills ``out`` (the sub-pixels) with the levels of the planar ``board``
        at rotation ``R`` and translation ``t``, ``off_board`` where a ray
        misses its pattern (its white margin included); returns the rays'
        depths to its plane (a view of a work buffer, overwritten by the next call)."""
        # The board plane in the camera frame: X = R p + t with p_z = 0. A ray d
        # meets it at depth lam = (n . t) / (n . d), n = R e_z, and the board
        # point there is p = R^T (lam d - t). Below, x and y are in squares and
        # shifted so that the square table's cell k is centred on k.
        pattern = board.pattern(appearance.margin_squares)
        scale = np.array([1 / pattern.cell, 1 / pattern.cell, 1.0])
        np.matmul((R * scale).T.astype(np.float32), self._rays_t, out=self._axes)
        x, y, lam = self._axes
        # Cell l of the table covers [x0 + l cell, x0 + (l + 1) cell]; the nearest lookup rounds.
        shifts = (pattern.x0 / pattern.cell + 0.5, pattern.y0 / pattern.cell + 0.5)
        with np.errstate(divide="ignore", invalid="ignore"):
            np.divide(np.float32(R[:, 2] @ t), lam, out=lam)
            np.greater(lam, 0, out=self._hit)  # False for NaN rays too
            miss = np.logical_not(self._hit, out=self._hit)
            for coord, axis, shift in ((x, R[:, 0], shifts[0]), (y, R[:, 1], shifts[1])):
                coord *= lam
                coord -= np.float32(axis @ t / pattern.cell + shift)
                np.copyto(coord, np.float32(_MISS), where=miss)
        if bow is not None and np.any(bow):
            x, y = self._bent_hits(board, R, t, pattern, shifts, np.asarray(bow, dtype=np.float64))
        levels = np.where(pattern.black, appearance.black, appearance.white).astype(np.float32)
        cv2.remap(levels, x.reshape(self._fine_shape), y.reshape(self._fine_shape),
                  cv2.INTER_NEAREST, dst=out, borderMode=cv2.BORDER_CONSTANT, borderValue=off_board)
        return lam

    def _target_levels(self, target: MultiBoard, T_cam_target: np.ndarray, appearance: Appearance,
                       bow: Optional[np.ndarray] = None) -> None:
        """Fills ``self._levels`` with a multi-board target: each sub-pixel
        takes the nearest board its ray meets (a depth buffer, by the depth
        to each board's plane: a bow of a millimetre does not reorder boards
        centimetres apart), and a board seen from behind is its unprinted
        back, at the background level. ``bow``: per board (b_x, b_y), or one
        for all."""
        nearest = np.full(self._fine_shape, np.inf, dtype=np.float32)
        self._levels.fill(appearance.background)
        levels = np.empty(self._fine_shape, dtype=np.float32)
        bows = [None] * len(target.boards) if bow is None else np.broadcast_to(bow_rows(bow), (len(target.boards), 2))
        for board, T, board_bow in zip(target.boards, target.poses, bows):
            T_cam_board = compose(T_cam_target, T)
            R, t = pose_rotation(T_cam_board), T_cam_board[4:]
            lam = self._plane_levels(board, R, t, appearance, board_bow, levels, -1.0).reshape(self._fine_shape)
            closer = (levels >= 0) & (lam < nearest)
            nearest[closer] = lam[closer]
            self._levels[closer] = levels[closer] if faces_camera(board, T_cam_board) else appearance.background

    def _bent_hits(self, board, R, t, pattern, shifts, bow):
        """Where the rays meet the bent board (heights :func:`conica.bow.bow_height`),
        as the table lookups x, y of board_levels. The board point along a ray
        d at depth lam is p = R^T (lam d - t); its depth solves
        p_z(lam) = z(p_x, p_y) by fixed-point steps lam = (n . t + z) / (n . d)
        from the plane's hit: a bow's slope over the pattern is at most about
        4 |b| / side (under 1 % for the bows of real boards), so each step
        gains two digits and three leave the hit within 1e-6 of the bow (under
        a nanometre for a millimetre's bow). Beyond
        the pattern (the background) the height is that of its edge, so that
        the steps stay bounded there."""
        rows, cols = pattern.black.shape
        x_span = (pattern.x0, pattern.x0 + cols * pattern.cell)
        y_span = (pattern.y0, pattern.y0 + rows * pattern.cell)
        xt, yt, nt = R.T @ t
        bx = np.full(self._rays_t.shape[1], np.float32(_MISS))
        by = bx.copy()
        with np.errstate(all="ignore"):  # rays along the board's plane, or without a ray (NaN), miss it
            # Only rays whose plane hit lies on the pattern or near it (a bow
            # moves a hit by about its slope times the depth) are followed.
            xd, yd, nd = (R.T @ self._rays_t).astype(np.float64)
            lam = nt / nd
            px, py = lam * xd - xt, lam * yd - yt
            reach = 0.25 * max(x_span[1] - x_span[0], y_span[1] - y_span[0])
            near = np.flatnonzero((lam > 0) & (px > x_span[0] - reach) & (px < x_span[1] + reach)
                                  & (py > y_span[0] - reach) & (py < y_span[1] + reach))
            xd, yd, nd, lam = xd[near], yd[near], nd[near], lam[near]
            for _ in range(3):
                px, py = lam * xd - xt, lam * yd - yt
                z = bow_height(np.clip(px, *x_span), np.clip(py, *y_span), board.points, bow)
                lam = (nt + z) / nd
            hit = lam > 0
        near, lam = near[hit], lam[hit]
        bx[near] = (lam * xd[hit] - xt) / pattern.cell - shifts[0]
        by[near] = (lam * yd[hit] - yt) / pattern.cell - shifts[1]
        return bx, by

    def render(self, board: Checkerboard, T_cam_board: np.ndarray, rng: RandomLike = None,
               appearance: Optional[Appearance] = None, bow: Optional[np.ndarray] = None) -> np.ndarray:
        """The ``(h, w)`` uint8 image of ``board`` at ``T_cam_board``, bent by ``bow`` (b_x, b_y metres;
        per board of a multi-board target, :meth:`board_levels`)."""
        look = appearance or Appearance()
        gen = as_generator(rng)
        image = self.board_levels(board, T_cam_board, look, bow)
        if look.blur_sigma > 0:
            image = cv2.GaussianBlur(image, (0, 0), look.blur_sigma, borderType=cv2.BORDER_REPLICATE)
        direction = gen.uniform(0, 2 * np.pi)
        ramp = self._u_rel * np.float32(np.cos(direction)) + self._v_rel * np.float32(np.sin(direction))
        exposure = gen.uniform(*look.exposure)
        gain = np.float32(exposure) * (1 - np.float32(look.vignetting) * self._angle_fraction_sq) \
            * (1 + np.float32(look.gradient) * ramp)
        grey = image * gain * np.float32(255)
        if look.noise_sigma > 0:
            grey += gen.normal(0.0, look.noise_sigma, grey.shape).astype(np.float32)
        grey[~self._any_light] = 0.0
        return np.clip(np.rint(grey), 0, 255).astype(np.uint8)


def render_board(camera: CameraModel, board: Checkerboard, T_cam_board: np.ndarray, supersample: int = 3,
                 *, max_angle: Optional[float] = None, rng: RandomLike = None,
                 appearance: Optional[Appearance] = None) -> np.ndarray:
    """The ``(h, w)`` uint8 grey image of ``board`` seen by ``camera`` at pose
    ``T_cam_board`` (qw qx qy qz tx ty tz, board frame to camera frame: conica.transforms).

    ``max_angle`` (radians) is the lens's image circle: rays beyond it are
    black. ``rng`` (a numpy Generator or a seed; None: seed 0) drives the
    noise and lighting, so equal seeds give equal images. To render many
    frames through one camera, make one :class:`Renderer` and call its
    ``render``: the sub-pixel rays are then unprojected only once.
    """
    return Renderer(camera, supersample, max_angle).render(board, T_cam_board, rng, appearance)
