"""The stated bounds of the batch kernels that are not the scalar model bit
for bit (docs/benchmarks.md; kProjectTolerance and kUnprojectTolerance in
cpp/include/conica/batch/dispatch.hpp): KB4's and FOV's projections take
their angle from a vector atan2 and FOV's and KB4's unprojections their
sine and cosine from vector polynomials, so their pixels and rays may differ from the scalar
model's (the calls with jacobians=True) by a few ulps; their valid flags
never do. Every other batch call is compared bit for bit."""

from __future__ import annotations

import numpy as np

import conica

# Each pixel coordinate u within PROJECT_TOLERANCE (max(fu, fv) + |u|) of the scalar model's u.
PROJECT_TOLERANCE = {"kb4": 1e-14, "fov": 1e-14}
# Each coordinate of a unit ray within UNPROJECT_TOLERANCE of the scalar model's.
UNPROJECT_TOLERANCE = {"fov": 4e-15, "kb4": 2e-15}
_MODEL_OF_CLASS = {cls: name for name, cls in conica.MODELS.items()}


def _close(actual: np.ndarray, expected: np.ndarray, allowed: np.ndarray | float) -> bool:
    """NaN in the same places, and within `allowed` elsewhere (bit for bit where it is 0)."""
    if np.all(allowed == 0.0):
        return np.array_equal(actual, expected, equal_nan=True)
    finite = ~np.isnan(expected)
    return np.array_equal(np.isnan(actual), ~finite) and bool(
        np.all(np.abs(actual - expected)[finite] <= np.broadcast_to(allowed, expected.shape)[finite])
    )


def pixels_match(cam, uv: np.ndarray, uv_scalar: np.ndarray) -> bool:
    """Whether the batch pixels uv are the scalar model's uv_scalar (within PROJECT_TOLERANCE)."""
    tolerance = PROJECT_TOLERANCE.get(_MODEL_OF_CLASS[type(cam)], 0.0)
    return _close(uv, uv_scalar, tolerance * (max(cam.params[0], cam.params[1]) + np.abs(uv_scalar)))


def rays_match(cam, rays: np.ndarray, rays_scalar: np.ndarray) -> bool:
    """Whether the batch rays are the scalar model's rays_scalar (within UNPROJECT_TOLERANCE)."""
    return _close(rays, rays_scalar, UNPROJECT_TOLERANCE.get(_MODEL_OF_CLASS[type(cam)], 0.0))
