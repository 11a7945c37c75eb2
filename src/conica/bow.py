"""The out-of-plane bow of a planar board, solved with the calibration.

A printed board is rarely flat: mrcal finds a bow of about half a millimetre
on the boards of real calibration sets, and a calibration that assumes a flat
board absorbs it into the lens (issue 15 measured 1.65 px on
``opencv_fisheye_stereo_jy``). The bow is mrcal's ``calobject_warp``, two
parabolic terms over the board's extent:

    z_i = b_x (1 - xr_i^2) + b_y (1 - yr_i^2),   xr = (2 x - x0 - x1) / (x1 - x0),  yr likewise,

so ``b_x`` and ``b_y`` are the heights, along the board's normal (its +z),
of the middle of the board above its edges along x and along y, in the
board's units; ``(x0, x1)`` and ``(y0, y1)`` span the board's points. The
solver takes it as a basis ``B_i`` per point, ``X_i(b) = X_i + B_i b``
(``cpp/include/conica/calib/problem.hpp``).

Every target kind bows. A planar target (every point at z = 0: a
checkerboard, an AprilGrid, a ChArUco board) has one bow ``(2,)``. A
multi-board target (:class:`conica.multiboard.MultiBoard`, boards glued on a
frame) has one bow per board, ``(K, 2)`` with ``(K, 2, 2)`` covariances:
board ``k``'s parabolas run over its own span, along its own normal in the
target frame, ``R_target_board e_z``, so its points move by

    B_i = R_k e_z [1 - xr_i^2, 1 - yr_i^2]   (xr, yr over board k's own points),

and the solver gives each board its own bow group (``bow_group``, problem.hpp).
The ``target_*`` functions take the target itself and serve both kinds.

:func:`bow_determined` is the rule that keeps the bow only where the views
determine it: it is held at zero (a rigid board) when its covariance is
rank deficient or its standard deviation exceeds :data:`MAX_BOW_STDDEV` of
the board's extent. It applies to each board of a multi-board target on its
own (:func:`boards_not_determined`): a board it rejects is held flat (its
row of the bow is NaN) while the others bow.
"""

from __future__ import annotations

from typing import Dict, List, Optional

import numpy as np

from .multiboard import MultiBoard
from .transforms import pose_rotation

__all__ = ["BOW_SIZE", "MAX_BOW_STDDEV", "bow_basis", "can_bow", "bow_height", "bent_points", "board_extent",
           "bow_determined", "bow_stddev", "bow_mapping", "bow_text", "is_multiboard", "board_labels",
           "target_can_bow", "target_basis", "bow_groups", "target_bent_points", "flat_bow", "bow_rows",
           "bow_covariances", "boards_not_determined", "held_flat", "target_bow_mapping", "target_bow_text",
           "solved_basis", "bow_list"]

#: The bow's parameters: b_x, b_y.
BOW_SIZE = 2
#: The largest standard deviation of a determined bow, as a fraction of the
#: board's extent: 0.5 mm on a 25 cm board, the size of the bows mrcal
#: reports; a bow known no better than its own size says nothing.
MAX_BOW_STDDEV = 0.002


def _span(points: np.ndarray) -> Optional[tuple]:
    """``(lo, hi)`` of a planar board's points in x and y; None for a target
    that is not planar at z = 0 or has no extent in x or y."""
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[0] < 3 or np.any(points[:, 2] != 0.0):
        return None
    lo, hi = points[:, :2].min(axis=0), points[:, :2].max(axis=0)
    return None if np.any(hi <= lo) else (lo, hi)


def _parabola(v: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """1 - r^2 with r = (2 v - lo - hi) / (hi - lo): 1 in the middle of [lo, hi], 0 at its ends."""
    return 1.0 - ((2 * v - lo - hi) / (hi - lo)) ** 2


def bow_basis(points: np.ndarray) -> Optional[np.ndarray]:
    """``(P, 3, 2)``: how the bow moves each of a planar board's ``points``
    ``(P, 3)`` (the module text); None for a target that is not planar at
    z = 0 or has no extent in x or y."""
    span = _span(points)
    if span is None:
        return None
    (x0, y0), (x1, y1) = span
    points = np.asarray(points, dtype=np.float64)
    basis = np.zeros((len(points), 3, BOW_SIZE))
    basis[:, 2, 0] = _parabola(points[:, 0], x0, x1)
    basis[:, 2, 1] = _parabola(points[:, 1], y0, y1)
    return basis


def can_bow(points: np.ndarray) -> bool:
    """Whether a target of these points bows (it is a planar board at z = 0)."""
    return _span(points) is not None


def bow_height(x: np.ndarray, y: np.ndarray, points: np.ndarray, bow: np.ndarray) -> np.ndarray:
    """The bent surface's height z at board positions ``x``, ``y`` (any
    shape; the parabolas continue past the points' span, over the margin):
    what a renderer intersects its rays with. Raises ValueError for a target
    that cannot bow."""
    span = _span(points)
    if span is None:
        raise ValueError("only a planar board (every point at z = 0) can bow")
    (x0, y0), (x1, y1) = span
    return float(bow[0]) * _parabola(x, x0, x1) + float(bow[1]) * _parabola(y, y0, y1)


def bent_points(points: np.ndarray, bow: Optional[np.ndarray]) -> np.ndarray:
    """The board's ``points`` bent by ``bow`` (b_x, b_y); the points
    themselves for no bow or a target that cannot bow."""
    points = np.asarray(points, dtype=np.float64)
    basis = bow_basis(points) if bow is not None else None
    if basis is None:
        return points
    return points + basis @ np.asarray(bow, dtype=np.float64)


def board_extent(points: np.ndarray) -> float:
    """The larger side of the points' bounding box in x and y."""
    points = np.asarray(points, dtype=np.float64)
    return float(np.max(points[:, :2].max(axis=0) - points[:, :2].min(axis=0)))


def bow_determined(bow: np.ndarray, covariance: Optional[np.ndarray], message: str, extent: float) -> str:
    """Why a solved bow is not determined by the views, or "" when it is
    (the rule of the module text)."""
    if covariance is None:
        return f"its covariance: {message}" if "rank deficient" in message else ""
    sd = bow_stddev(covariance)
    if np.any(sd > MAX_BOW_STDDEV * extent):
        return (f"bow = ({bow[0]:.3g}, {bow[1]:.3g}) +- ({sd[0]:.2g}, {sd[1]:.2g}): these views do not determine it "
                f"to {MAX_BOW_STDDEV:.1%} of the board's {extent:.3g}")
    return ""


def bow_stddev(covariance: np.ndarray) -> np.ndarray:
    """``(2,)`` standard deviations of b_x and b_y from their covariance."""
    return np.sqrt(np.maximum(np.diag(covariance), 0.0))


def bow_mapping(bow: np.ndarray, covariance: Optional[np.ndarray]) -> dict:
    """A result file's ``board_bow`` (camera.yaml, rig.yaml): b_x_m, b_y_m and,
    with a covariance, stddev_m; plain YAML types."""
    out = {"b_x_m": float(bow[0]), "b_y_m": float(bow[1])}
    if covariance is not None:
        out["stddev_m"] = [float(v) for v in bow_stddev(covariance)]
    return out


def bow_text(bow: np.ndarray, covariance: Optional[np.ndarray], plus_minus: str = "+-") -> str:
    """``"(b_x, b_y) mm +- (sd_x, sd_y)"`` of a bow in metres, for people."""
    text = "({:.3f}, {:.3f}) mm".format(*(1e3 * np.asarray(bow)))
    if covariance is not None:
        text += " {} ({:.3f}, {:.3f})".format(plus_minus, *(1e3 * bow_stddev(covariance)))
    return text


# ---- every target kind: a planar board (one bow) or a multi-board target (one per board) ----

def is_multiboard(target) -> bool:
    """Whether ``target`` bows board by board (a multi-board target)."""
    return isinstance(target, MultiBoard)


def board_labels(target) -> List[str]:
    """A name per bowing board: "board k (its name)" on a multi-board target,
    the target's own name for a planar board."""
    if is_multiboard(target):
        return [f"board {k} ({b.name})" for k, b in enumerate(target.boards)]
    return [target.name]


def target_can_bow(target) -> bool:
    """Whether ``target`` bows: a planar board at z = 0, or a multi-board
    target each of whose boards is one."""
    if is_multiboard(target):
        return all(can_bow(b.points) for b in target.boards)
    return can_bow(target.points)


def target_basis(target) -> Optional[np.ndarray]:
    """``(P, 3, 2)``: how the bow moves each of the target's points (its
    ``points`` order); None for a target that cannot bow."""
    if not target_can_bow(target):
        return None
    if not is_multiboard(target):
        return bow_basis(target.points)
    return np.concatenate([pose_rotation(T) @ bow_basis(b.points) for b, T in zip(target.boards, target.poses)])


def bow_groups(target) -> Optional[np.ndarray]:
    """``(P,)`` the board of each point of a multi-board target (its bow
    group); None for a planar board (one group)."""
    if not is_multiboard(target):
        return None
    return target.board_of(target.ids)


def flat_bow(target) -> np.ndarray:
    """A flat start: ``(2,)`` zeros for a planar board, ``(K, 2)`` for K boards."""
    return np.zeros((len(target.boards), BOW_SIZE)) if is_multiboard(target) else np.zeros(BOW_SIZE)


def bow_rows(bow: np.ndarray) -> np.ndarray:
    """``(K, 2)``: a bow of either shape as rows, one per board (K = 1 for ``(2,)``)."""
    return np.asarray(bow, dtype=np.float64).reshape(-1, BOW_SIZE)


def bow_covariances(covariance: Optional[np.ndarray], boards: int) -> List[Optional[np.ndarray]]:
    """Per board its ``(2, 2)`` covariance, None where there is none (no
    covariance at all, or a board held flat: NaN)."""
    if covariance is None:
        return [None] * boards
    blocks = np.asarray(covariance, dtype=np.float64).reshape(-1, BOW_SIZE, BOW_SIZE)
    return [None if np.isnan(c).any() else c for c in blocks]


def solved_basis(target, bow: np.ndarray) -> Optional[np.ndarray]:
    """``(P, 3, 2 G)``: how each point moves with the solved bows, the G
    bowing boards' (b_x, b_y) side by side (board order; NaN rows of ``bow``,
    boards held flat, have no columns, and their points none of the others');
    None for a target that cannot bow or with no bowing board."""
    basis = target_basis(target)
    if basis is None:
        return None
    bowing = ~np.isnan(bow_rows(bow)).any(axis=1)
    if not bowing.any():
        return None
    groups = bow_groups(target)
    board = np.zeros(len(basis), dtype=np.int64) if groups is None else groups
    column = (np.cumsum(bowing) - 1)[board]
    out = np.zeros((len(basis), 3, BOW_SIZE * int(bowing.sum())))
    for g in range(int(bowing.sum())):
        on = bowing[board] & (column == g)
        out[on, :, BOW_SIZE * g:BOW_SIZE * (g + 1)] = basis[on]
    return out


def bow_list(bow: np.ndarray) -> list:
    """A bow as plain numbers for a result file: ``[b_x, b_y]``, or one such
    pair per board, None for a board held flat."""
    rows = [[None if np.isnan(v) else float(v) for v in row] for row in bow_rows(bow)]
    return rows[0] if np.ndim(bow) == 1 else rows


def target_bent_points(target, bow: Optional[np.ndarray]) -> np.ndarray:
    """The target's points bent by ``bow`` (``(2,)`` or ``(K, 2)``; NaN rows
    are boards held flat); the points themselves for no bow or a target
    that cannot bow."""
    points = np.asarray(target.points, dtype=np.float64)
    basis = target_basis(target) if bow is not None else None
    if basis is None:
        return points
    rows = np.nan_to_num(bow_rows(bow))
    groups = bow_groups(target)
    per_point = rows[np.zeros(len(points), dtype=np.int64) if groups is None else groups]
    return points + np.einsum("pij,pj->pi", basis, per_point)


def boards_not_determined(target, bow: np.ndarray, covariance: Optional[np.ndarray], message: str) -> Dict[int, str]:
    """Per board that the views do not determine (:func:`bow_determined` on
    each board, over its own extent), why; boards held flat already (NaN
    rows) are left out. Empty when every bowing board is determined."""
    rows = bow_rows(bow)
    boards = target.boards if is_multiboard(target) else [target]
    out = {}
    for k, (b, row, cov) in enumerate(zip(boards, rows, bow_covariances(covariance, len(rows)))):
        if np.isnan(row).any():
            continue
        if covariance is not None and cov is None:
            out[k] = "the solve has no covariance of its bow (none of its corners was used)"
            continue
        why = bow_determined(row, cov, message, board_extent(b.points))
        if why:
            out[k] = why
    return out


def held_flat(bow: np.ndarray, held: Dict[int, str]) -> Optional[np.ndarray]:
    """``bow`` with the boards in ``held`` held flat (NaN rows); None when no
    board is left to bow (a single board is either bowed or rigid)."""
    rows = bow_rows(bow).copy()
    rows[list(held)] = np.nan
    if np.isnan(rows).all():
        return None
    return rows.reshape(np.shape(bow))


def target_bow_mapping(target, bow: np.ndarray, covariance: Optional[np.ndarray],
                       held: Dict[int, str]) -> object:
    """A result file's ``board_bow`` of ``target``: :func:`bow_mapping` for
    a planar board; for a multi-board target a list of the same mappings,
    one per board with its ``board`` index and ``name``, ``held`` (why) for a
    board held flat."""
    if not is_multiboard(target):
        return bow_mapping(bow, covariance)
    out = []
    rows = bow_rows(bow)
    for k, (b, row, cov) in enumerate(zip(target.boards, rows, bow_covariances(covariance, len(rows)))):
        entry = {"board": k, "name": b.name}
        entry.update({"held": held.get(k, "held flat")} if np.isnan(row).any() else bow_mapping(row, cov))
        out.append(entry)
    return out


def target_bow_text(target, bow: np.ndarray, covariance: Optional[np.ndarray], plus_minus: str = "+-") -> str:
    """:func:`bow_text` of a planar board; per board "board k (b_x, b_y) mm
    +- (...)" of a multi-board target, "board k flat" for a board held flat."""
    if not is_multiboard(target):
        return bow_text(bow, covariance, plus_minus)
    rows = bow_rows(bow)
    parts = [f"board {k} " + ("held flat" if np.isnan(row).any() else bow_text(row, cov, plus_minus))
             for k, (row, cov) in enumerate(zip(rows, bow_covariances(covariance, len(rows))))]
    return "; ".join(parts)
