"""Giving a detected checkerboard grid the board's corner ids.

OpenCV returns a ``cols x rows`` grid row by row, but from which corner it
starts depends on the view: the same board can come back turned by 180°
(and, for a square board, by 90°) or mirrored. :func:`label_grid` maps a
detection onto the ids of :class:`conica.Checkerboard` by one rule, the same
for every frame, so that corner ``k`` is the same physical corner in all of
them:

1. Handedness. Of the relabellings that keep the grid's shape, keep those
   whose board x and y axes turn the same way in the image as the camera's
   u and v (the board's printed side faces the camera, board z pointing away
   from it, as for an upright board in ``targets.py``).
2. Colours. The square inside the cell between corners (c, r), (c+1, r),
   (c, r+1), (c+1, r+1) is black exactly when c + r is even (targets.py).
   Keep the relabellings whose dark cells are the even ones. When the
   board is not symmetric (cols + rows odd) one relabelling remains.
3. Symmetric boards (cols + rows even) cannot be told from their half turn
   by colour: keep the relabelling whose board x axis (corner 0 to corner
   cols - 1) points most nearly along the image's +u. This is consistent
   across frames as long as the board is not turned by more than 90° about
   the line of sight between them; a single camera's calibration does not
   depend on it, since the corner grid maps onto itself under the half turn.
"""

from __future__ import annotations

from typing import List, Tuple

import numpy as np

from ..targets import Checkerboard

__all__ = ["label_grid"]

#: Mean gray-level difference between the two cell parities below which the
#: colours are not used (a washed-out or unevenly lit board).
MIN_COLOUR_CONTRAST = 8.0


def _relabellings(board: Checkerboard) -> List[np.ndarray]:
    """Index grids ``A`` (rows x cols): board corner (col, row) is detection ``A[row, col]``."""
    idx = np.arange(board.num_points).reshape(board.rows, board.cols)
    grids = [idx, idx[::-1, ::-1], idx[::-1, :], idx[:, ::-1]]
    if board.cols == board.rows:
        t = idx.T
        grids += [t, t[::-1, ::-1], t[::-1, :], t[:, ::-1]]
    return grids


def _handedness(grid: np.ndarray) -> float:
    """Sum of the signs of (d corner / d col) x (d corner / d row) over the cells."""
    d_col = grid[:-1, 1:] - grid[:-1, :-1]
    d_row = grid[1:, :-1] - grid[:-1, :-1]
    return float(np.sign(d_col[..., 0] * d_row[..., 1] - d_col[..., 1] * d_row[..., 0]).sum())


def _cell_intensities(grid: np.ndarray, gray: np.ndarray) -> np.ndarray:
    """Mean gray level of a small patch at the centre of every cell, (rows-1, cols-1)."""
    quads = np.stack([grid[:-1, :-1], grid[:-1, 1:], grid[1:, :-1], grid[1:, 1:]])
    centres = quads.mean(axis=0)
    side = np.minimum(np.linalg.norm(quads[1] - quads[0], axis=-1), np.linalg.norm(quads[2] - quads[0], axis=-1))
    h, w = gray.shape
    out = np.empty(centres.shape[:2])
    for r in range(centres.shape[0]):
        for c in range(centres.shape[1]):
            x, y = centres[r, c]
            rad = max(1, int(0.2 * side[r, c]))
            x0, x1 = int(np.clip(round(x) - rad, 0, w - 1)), int(np.clip(round(x) + rad + 1, 1, w))
            y0, y1 = int(np.clip(round(y) - rad, 0, h - 1)), int(np.clip(round(y) + rad + 1, 1, h))
            out[r, c] = gray[y0:y1, x0:x1].mean()
    return out


def label_grid(corners: np.ndarray, gray: np.ndarray, board: Checkerboard) -> Tuple[np.ndarray, str]:
    """The detected ``corners`` (OpenCV order, ``(cols * rows, 2)``) in board
    id order, and how the order was decided: ``"colour"`` or ``"symmetric-rule"``
    (see the module text)."""
    det = np.asarray(corners, dtype=np.float64).reshape(board.num_points, 2)
    grids = [det[a] for a in _relabellings(board)]
    grids = [g for g in grids if _handedness(g) > 0] or grids

    parity = (np.add.outer(np.arange(board.rows - 1), np.arange(board.cols - 1)) % 2) == 0
    contrast = []
    for g in grids:
        cells = _cell_intensities(g, gray)
        contrast.append(cells[~parity].mean() - cells[parity].mean())
    by_colour = [g for g, k in zip(grids, contrast) if k > MIN_COLOUR_CONTRAST]
    how = "colour" if len(by_colour) == 1 else "symmetric-rule"
    if by_colour:
        grids = by_colour

    def x_axis_u(g: np.ndarray) -> float:
        d = g[0, -1] - g[0, 0]
        return float(d[0] / (np.linalg.norm(d) + 1e-300))

    best = max(grids, key=x_axis_u)
    return best.reshape(-1, 2), how
