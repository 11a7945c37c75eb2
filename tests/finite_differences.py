"""Finite-difference Jacobians of the batch API, to check the analytic ones.

Each derivative is a central difference D(h) refined by one Richardson step,
(4 D(h/2) - D(h)) / 3, which cancels the h^2 term: the remaining truncation
error is O(h^4), far below the 1e-6 tolerance even where a model curves
sharply (near a fold, far out on a fisheye's asymptote), while h stays large
enough for the rounding noise (about ulps * |f| / h) to be small.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

import conica


def _richardson(difference: Callable[[float], np.ndarray], h) -> np.ndarray:
    return (4 * difference(h / 2) - difference(h)) / 3


def d_uv_d_X(camera: conica.CameraModel, X: np.ndarray, rel_step: float) -> np.ndarray:
    """(n, 2, 3), step ``rel_step * |X|`` per point."""
    out = np.empty((len(X), 2, 3))
    for j in range(3):
        e = np.zeros(3)
        e[j] = 1

        def central(h, e=e):
            step = (h * np.linalg.norm(X, axis=1))[:, None]
            return (camera.project(X + step * e)[0] - camera.project(X - step * e)[0]) / (2 * step)

        out[:, :, j] = _richardson(central, rel_step)
    return out


def d_ray_d_uv(camera: conica.CameraModel, uv: np.ndarray, step_px: float) -> np.ndarray:
    """(n, 3, 2), step ``step_px`` pixels."""
    out = np.empty((len(uv), 3, 2))
    for j in range(2):
        e = np.zeros(2)
        e[j] = 1

        def central(h, e=e):
            return (camera.unproject(uv + h * e)[0] - camera.unproject(uv - h * e)[0]) / (2 * h)

        out[:, :, j] = _richardson(central, step_px)
    return out


def _project_with_offset(camera: conica.CameraModel, X: np.ndarray, i: int, offsets: np.ndarray) -> np.ndarray:
    """Pixels of X[k] by the camera whose parameter i is moved by offsets[k]
    (one camera per distinct offset)."""
    cls = type(camera)
    out = np.empty((len(X), 2))
    for offset in np.unique(offsets):
        rows = offsets == offset
        p = camera.params.copy()
        p[i] += offset
        out[rows] = cls.from_params(p, size=camera.size).project(X[rows])[0]
    return out


def d_uv_d_params(camera: conica.CameraModel, X: np.ndarray, rel_step: float):
    """(n, 2, N) and the steps used, (n, N).

    A parameter's step starts at ``rel_step * max(1, |p|)`` and is halved per
    point, down to a power of 2, until it moves that point's pixel by at most
    ``rel_step`` of its distance from the principal point, and keeps it valid
    (a distortion coefficient multiplies r^6, say, so one step for every point
    would be far outside the linear range out at r = 20). Central differences
    where both neighbours are inside the model's bounds; at a bound (alpha = 0
    or 1 for EUCM, say) the second-order one-sided formula
    (-3 f(p) + 4 f(p + h) - f(p + 2h)) / 2h, stepping into the domain.
    """
    cls = type(camera)
    p0 = camera.params
    uv0 = camera.project(X)[0]
    reach = np.linalg.norm(uv0 - p0[2:4], axis=1) + 1.0
    out = np.empty((len(X), 2, len(p0)))
    steps = np.empty((len(X), len(p0)))
    for i, (lo, hi) in enumerate(zip(cls.lower_bounds, cls.upper_bounds)):
        h0 = rel_step * max(1.0, abs(p0[i]))
        central = p0[i] - h0 > lo and p0[i] + h0 < hi
        sign = 1.0 if central or p0[i] - h0 <= lo else -1.0  # one-sided: step into the domain
        h = np.full(len(X), 2.0 ** np.floor(np.log2(h0)))
        for _ in range(60):
            moved = np.linalg.norm(_project_with_offset(camera, X, i, 2 * sign * h) - uv0, axis=1)
            too_far = ~(moved <= 2 * rel_step * reach)
            if not too_far.any():
                break
            h[too_far] /= 2

        def difference(scale, i=i, h=h, sign=sign, central=central):
            d = scale * h
            if central:
                return ((_project_with_offset(camera, X, i, d) - _project_with_offset(camera, X, i, -d))
                        / (2 * d[:, None]))
            return sign * (-3 * uv0 + 4 * _project_with_offset(camera, X, i, sign * d)
                           - _project_with_offset(camera, X, i, 2 * sign * d)) / (2 * d[:, None])

        out[:, :, i] = _richardson(difference, 1.0)
        steps[:, i] = h
    return out, steps


def assert_matches(analytic: np.ndarray, numeric: np.ndarray, rtol: float, atol: np.ndarray, what: str) -> None:
    """Every entry within ``rtol * |numeric| + atol``; ``atol`` (broadcast
    against the Jacobians) is the rounding noise of the differences, the
    smallest difference they can resolve."""
    bound = rtol * np.abs(numeric) + atol
    bad = ~(np.abs(analytic - numeric) <= bound)
    if bad.any():
        i = int(np.argwhere(bad)[0][0])
        raise AssertionError(f"{what}: {int(bad.sum())} entries off at {int(bad.any(axis=(1, 2)).sum())} points; "
                             f"first, point {i}:\nanalytic\n{analytic[i]}\nnumeric\n{numeric[i]}")
