"""A synthetic calibration dataset: board images with their ground truth."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Callable, Optional, Sequence, Union

import cv2
import numpy as np

from ..bow import BOW_SIZE, is_multiboard, target_bent_points, target_can_bow
from ..multiboard import MultiBoard
from ..targets import Checkerboard
from ..transforms import compose, transform
from .folder import new_folder
from .lens import Lens
from .poses import sample_poses
from .presets import resolve_lens
from .proxy import pose_proxy
from .render import Appearance, Renderer, seen_points
from .truth import FrameTruth, Truth, write_truth

__all__ = ["DEFAULT_BOARD", "render_dataset"]

#: 9 x 6 inner corners of 30 mm: cols + rows is odd, so the colours tell a
#: detection from its half-turn (see conica.targets).
DEFAULT_BOARD = Checkerboard(cols=9, rows=6, square=0.03)

Progress = Callable[[int, int], None]
#: The smallest spacing of a coded board's proxy corners in pixels: about a
#: tag's (or a square's) side, so that the codes' bits are a few pixels wide.
CODED_MIN_PROXY_SQUARE_PX = 20.0
#: The largest tilt of a multi-board target's proxy from facing the camera:
#: its boards already stand at an angle to it (55 degrees for a cube corner).
MULTIBOARD_MAX_TILT_DEG = 30.0


def _target_bow(board, bow) -> np.ndarray:
    """``bow`` as ``board`` bends: ``(2,)`` for a planar board, ``(K, 2)``
    for a multi-board target (a ``(2,)`` bow for each board alike). Raises
    ValueError for a target that cannot bow or a bow of another shape."""
    if not target_can_bow(board):
        raise ValueError(f"{board.name} cannot bow: only planar boards can")
    bow = np.asarray(bow, dtype=np.float64)
    if not is_multiboard(board):
        if bow.shape != (BOW_SIZE,):
            raise ValueError(f"a planar board's bow is (b_x, b_y), got shape {bow.shape}")
        return bow
    K = len(board.boards)
    if bow.shape == (BOW_SIZE,):
        return np.tile(bow, (K, 1))
    if bow.shape != (K, BOW_SIZE):
        raise ValueError(f"a bow of {K} boards is (b_x, b_y) or one per board, ({K}, 2); got shape {bow.shape}")
    return bow


def render_dataset(lens: Union[Lens, str, Path], out, frames: int = 30, board=None,
                   seed: int = 0, force: bool = False, supersample: int = 3,
                   appearance: Optional[Appearance] = None, progress: Optional[Progress] = None,
                   may_replace: Optional[Callable[[Path], bool]] = None, partial: bool = False,
                   bow: Optional[Sequence[float]] = None) -> Truth:
    """Renders ``frames`` board images through ``lens`` into the folder ``out``.

    Writes ``out/img_000.png``, ... and ``out/truth.json`` (see
    :mod:`conica.synth.truth` and docs/synthetic.md) and returns the
    :class:`~conica.synth.truth.Truth`. ``lens`` is a :class:`Lens`, a preset
    name (:data:`conica.synth.presets.PRESETS`) or a YAML camera file's path. Poses
    come from :func:`conica.synth.sample_poses`; everything random is drawn
    from one generator seeded with ``seed``, so a seed gives the same
    dataset. A non-empty ``out`` is refused unless ``force`` (or
    ``may_replace(out)`` is true); the folder appears only when complete.
    ``progress(done, total)`` is called after each image. ``board`` is a
    Checkerboard, an AprilGrid or a ChArUco board; a coded board is placed
    by its proxy checkerboard (:mod:`conica.synth.proxy`), and with
    ``partial`` so that parts of it may leave the image or the image circle;
    a multi-board target (:class:`~conica.multiboard.MultiBoard`) likewise,
    each ray showing the nearest of its boards. A corner that does not
    project, or (multi-board) that the camera does not see (on a board's
    back or behind another board), has NaN pixels in the truth. ``bow``
    (b_x, b_y, metres: :mod:`conica.bow`) bends a planar board, and each
    board of a multi-board target alike; ``(K, 2)`` gives each of its K
    boards its own. The truth's corners are those of the bent boards.
    """
    if frames < 1:
        raise ValueError(f"frames must be >= 1, got {frames}")
    lens = resolve_lens(str(lens)) if isinstance(lens, (str, Path)) else lens
    board = board or DEFAULT_BOARD
    if bow is not None:
        bow = _target_bow(board, bow)
    points = target_bent_points(board, bow)
    look = appearance or Appearance()
    rng = np.random.default_rng(seed)
    with new_folder(out, force=force, may_replace=may_replace) as tmp:
        proxy, T_proxy_board = pose_proxy(board, partial)
        limits = {} if proxy is board else {"min_square_px": CODED_MIN_PROXY_SQUARE_PX}
        if isinstance(board, MultiBoard):
            limits["max_tilt_deg"] = MULTIBOARD_MAX_TILT_DEG
        poses = [compose(T, T_proxy_board)
                 for T in sample_poses(lens.camera, proxy, frames, rng, max_angle=lens.half_fov, **limits)]
        renderer = Renderer(lens.camera, supersample, lens.half_fov)
        width = max(3, len(str(frames - 1)))
        records = []
        for i, T in enumerate(poses):
            name = f"img_{i:0{width}d}.png"
            image = renderer.render(board, T, rng, look, bow)
            if not cv2.imwrite(str(tmp / name), image):
                raise OSError(f"{tmp / name}: cannot write the image")
            corners, valid = lens.camera.project(transform(T, points))
            if isinstance(board, MultiBoard):
                valid &= seen_points(board, T, look.margin_squares)
            corners[~valid] = np.nan
            records.append(FrameTruth(image=name, T_cam_board=T, corners_px=corners))
            if progress:
                progress(i + 1, frames)
        truth = Truth(camera=lens.camera, board=board, frames=records, lens=lens.name,
                      image_circle_deg=None if lens.half_fov is None else math.degrees(2 * lens.half_fov),
                      seed=seed, supersample=supersample, appearance=dataclasses.asdict(look),
                      bow=bow)
        write_truth(truth, tmp / "truth.json")
    return truth
