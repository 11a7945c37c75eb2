"""Sub-pixel X-junction positions by a saddle-point fit.

Where two dark and two light quadrants meet (a checkerboard corner, an
AprilGrid tag corner touching its gap square, a ChArUco chessboard corner)
the image is point-symmetric about the junction, I(c + v) = I(c - v), for
straight edges at any angle, under any symmetric blur. A quadratic

    I(x, y) ~ a x^2 + b x y + c y^2 + d x + e y + f

fitted by weighted least squares to the pixels around a point p (weights a
Gaussian of sigma r / 1.5 cut to a disc of radius r + 0.5 px) therefore has
its saddle point, where the gradient 2 a x + b y + d = b x + 2 c y + e = 0,
at the junction when p is the junction; from elsewhere the saddle point is
a Newton step towards it. :func:`saddle_points` takes ``ITERATIONS`` such
steps from each start, resampling the patch bilinearly at the new centre
(in float64, all corners of one radius at once; the least-squares solve is
a fixed matrix per radius). A fit with no saddle (4 a c - b^2 >= 0:
an edge, a blob, a flat patch) or a step longer than r marks the corner as
not found. Near the image border r shrinks so that the patch stays inside
the image; a corner within MIN_RADIUS_PX + 2 px of the border, or whose
saddle point is outside the image, is not found.

Why not ``cv2.cornerSubPix`` alone (issue 11): on renders with exact truth
(conica.synth, 3 x 3 sub-pixels, blur 0.7 px, noise 1.5 grey levels), from
starts within 0.5 px of the truth, the saddle fit with r = 0.6 of the
corner's clearance (``WINDOW_FRACTION`` below is 0.5; :func:`fit_clearance`
for the ChArUco detector) against cornerSubPix
with its best window: mean error 0.026 against 0.054 px through the pinhole
preset (AprilGrid, 2722 corners), 0.024 against 0.049 px through wide120
(ChArUco), 0.029 against 0.059 px through fisheye185 (AprilGrid, r = 0.4);
and cornerSubPix's errors are correlated along a tag's edges, so the
calibrations from them miss the true lens by 0.12-0.28 px through the
pinhole preset where the saddle fit's miss it by 0.03 px. Larger windows
help on nearly straight edges (pinhole) and hurt where the lens bends the
edges within the window (fisheye185: 0.029 px at r = 0.4 of the clearance,
0.057 px at 0.8), hence the middle value.

The detector (:mod:`conica.calib.detect_tags`) and the refinement pass
(:mod:`conica.calib.refine`) run cornerSubPix first, which captures a
corner from a few pixels away, and then this fit from its result.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Tuple

import numpy as np

from ..tag_boards import AprilGrid, Charuco
from ..targets import Checkerboard

__all__ = ["saddle_points", "corner_clearance", "fit_clearance", "fit_radii", "WINDOW_FRACTION", "MIN_RADIUS_PX",
           "MAX_RADIUS_PX"]

#: Fit radius as a fraction of the corner's clearance in pixels (:func:`corner_clearance`).
WINDOW_FRACTION = 0.5
MIN_RADIUS_PX = 2
MAX_RADIUS_PX = 12
ITERATIONS = 5


def corner_clearance(target) -> float:
    """Metres from a corner to the nearest edge that is not its own: an
    AprilGrid's gap square or its tag's 2-bit border (0.2 of the tag),
    whichever is smaller; a checkerboard's square; a ChArUco board's gap
    between square and marker."""
    if isinstance(target, AprilGrid):
        return min(target.tag_spacing * target.tag_size, 0.2 * target.tag_size)
    if isinstance(target, Charuco):
        return (target.square - target.marker) / 2
    if isinstance(target, Checkerboard):
        return target.square
    raise ValueError(f"no corner clearance for a {target.kind} target")


def fit_clearance(target) -> float:
    """Metres from a corner to the nearest point of an edge not its own,
    which bounds the fit's disc, as the ChArUco detector sizes it: a ChArUco
    board's marker corner, at sqrt(2) times the gap between square and
    marker; otherwise :func:`corner_clearance` (an AprilGrid's disc could
    reach 0.28 of the tag, where its code begins, but a larger radius
    measured worse through fisheye185, module text).

    Measured with 40 ChArUco views, detector and refinement pass: through
    the pinhole preset the radius from the gap alone (mostly 2-3 px) left
    the calibration 0.083 px from the true lens, from the marker corner
    0.044 px. The refinement pass keeps :func:`corner_clearance`: with this
    radius there, the corners it adds near fisheye185's image circle had a
    mean error of 0.046 px and one wrong id, against 0.034 px and none."""
    if isinstance(target, Charuco):
        return float(np.sqrt(2.0)) * corner_clearance(target)
    return corner_clearance(target)


def fit_radii(clearance_px: np.ndarray) -> np.ndarray:
    """The whole-pixel fit radius for corners of ``clearance_px``."""
    r = np.round(WINDOW_FRACTION * np.asarray(clearance_px, dtype=np.float64))
    return np.clip(np.nan_to_num(r, nan=MIN_RADIUS_PX), MIN_RADIUS_PX, MAX_RADIUS_PX).astype(int)


@lru_cache(maxsize=None)
def _fit_matrix(radius: int) -> np.ndarray:
    """The matrix that maps the patch of ``radius`` (``(2 n + 1)^2`` values,
    n = radius + 1, row by row) to the quadratic's a, b, c, d, e (module text)."""
    n = radius + 1
    ys, xs = np.mgrid[-n:n + 1, -n:n + 1].astype(np.float64)
    x, y = xs.ravel(), ys.ravel()
    r2 = x * x + y * y
    w = np.exp(-r2 / (2 * (radius / 1.5) ** 2)) * (r2 <= (radius + 0.5) ** 2)
    design = np.column_stack([x * x, x * y, y * y, x, y, np.ones_like(x)])
    return (np.linalg.pinv(design * w[:, None]) * w[None, :])[:5]


def _patches(image: np.ndarray, centres: np.ndarray, n: int) -> np.ndarray:
    """``(N, (2 n + 1)^2)``: ``image`` at each centre plus the whole offsets
    -n..n, interpolated bilinearly."""
    base = np.floor(centres).astype(np.int64)
    f = centres - base
    offsets = np.arange(-n, n + 2)
    h, w = image.shape
    rows = np.clip(base[:, 1, None] + offsets[None], 0, h - 1)
    cols = np.clip(base[:, 0, None] + offsets[None], 0, w - 1)
    grid = image[rows[:, :, None], cols[:, None, :]]  # (N, 2 n + 2, 2 n + 2)
    fx, fy = f[:, 0, None, None], f[:, 1, None, None]
    top = grid[:, :-1, :-1] * (1 - fx) + grid[:, :-1, 1:] * fx
    bottom = grid[:, 1:, :-1] * (1 - fx) + grid[:, 1:, 1:] * fx
    return (top * (1 - fy) + bottom * fy).reshape(centres.shape[0], -1)


def saddle_points(gray: np.ndarray, corners: np.ndarray, radii: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Each of ``corners`` ``(N, 2)`` moved to the saddle point of ``gray``
    near it, fitted within its radius of ``radii`` ``(N,)`` whole pixels;
    and which of them have one (module text)."""
    image = np.asarray(gray, dtype=np.float64)
    out = np.asarray(corners, dtype=np.float64).reshape(-1, 2).copy()
    found = np.isfinite(out).all(axis=1)
    out[~found] = 0.0
    h, w = image.shape[:2]
    border = np.floor(np.min(np.column_stack([out, w - 1 - out[:, 0], h - 1 - out[:, 1]]), axis=1)) - 2
    radii = np.minimum(np.asarray(radii, dtype=int).reshape(-1), border.astype(int))
    found &= radii >= MIN_RADIUS_PX
    radii = np.maximum(radii, MIN_RADIUS_PX)
    for radius in np.unique(radii):
        sel = np.where(radii == radius)[0]
        solve = _fit_matrix(int(radius))
        c = out[sel]
        ok = np.ones(sel.size, dtype=bool)
        for _ in range(ITERATIONS):
            a, b, cc, d, e = solve @ _patches(image, c, int(radius) + 1).T
            det = 4 * a * cc - b * b
            ok &= det < 0
            safe = np.where(det < 0, det, -1.0)
            step = np.column_stack([(b * e - 2 * cc * d) / safe, (b * d - 2 * a * e) / safe])
            ok &= np.linalg.norm(step, axis=1) <= radius
            c = np.where(ok[:, None], c + step, c)
        out[sel] = c
        found[sel] &= ok
    found &= (out[:, 0] >= 0) & (out[:, 0] <= w - 1) & (out[:, 1] >= 0) & (out[:, 1] <= h - 1)
    return out, found
