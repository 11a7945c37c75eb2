"""EUCM's batch calls run AVX-512 kernels where the CPU has them
(cpp/python/eucm_avx512.cpp), eight rows at a time. They must give the scalar
model's results bit for bit: the calls with jacobians=True run the scalar
model (conica/models/eucm.hpp) on every row, so the two are compared exactly,
on batches that are not a multiple of eight, that mix valid, invalid and
non-finite rows, and that are large enough to be split across threads."""

from __future__ import annotations

import numpy as np
import pytest
from camera_samples import samples_of
from sampling import plane_pixels, sphere_directions

EUCM_SAMPLES = samples_of("eucm")
BATCH_SIZES = [1, 7, 8, 9, 1003, 70_001]  # below, at and past one register; past the threading threshold


def _mixed_points(n: int, rng: np.random.Generator) -> np.ndarray:
    """Directions over the whole sphere (some behind every EUCM's limit) at
    random depths, with NaN and infinite rows among them."""
    X = sphere_directions(n) * rng.uniform(0.1, 100.0, size=(n, 1))
    X[rng.random(n) < 0.02] = np.nan
    X[rng.random(n) < 0.02, 0] = np.inf
    return np.ascontiguousarray(X)


def _mixed_pixels(cam, n: int, rng: np.random.Generator) -> np.ndarray:
    """Pixels over and well past the image (past eq. 39's radius for alpha > 0.5), with NaN rows."""
    width, height = cam.size
    uv = np.column_stack([rng.uniform(-2 * width, 3 * width, n), rng.uniform(-2 * height, 3 * height, n)])
    uv[: min(n, 64)] = plane_pixels(cam, azimuths=8)[: min(n, 64)]
    uv[rng.random(n) < 0.02] = np.nan
    return np.ascontiguousarray(uv)


@pytest.mark.parametrize("n", BATCH_SIZES)
@pytest.mark.parametrize("sample_id", EUCM_SAMPLES)
def test_batch_project_is_the_scalar_model_bit_for_bit(sample_id, n):
    cam = EUCM_SAMPLES[sample_id].camera()
    X = _mixed_points(n, np.random.default_rng(n))
    uv, valid = cam.project(X)
    uv_scalar, valid_scalar, _, _ = cam.project(X, jacobians=True)
    assert np.array_equal(valid, valid_scalar)
    assert np.array_equal(uv, uv_scalar, equal_nan=True)
    assert np.isnan(uv[~valid]).all() and np.isfinite(uv[valid]).all()


@pytest.mark.parametrize("n", BATCH_SIZES)
@pytest.mark.parametrize("sample_id", EUCM_SAMPLES)
def test_batch_unproject_is_the_scalar_model_bit_for_bit(sample_id, n):
    cam = EUCM_SAMPLES[sample_id].camera()
    uv = _mixed_pixels(cam, n, np.random.default_rng(n))
    rays, valid = cam.unproject(uv)
    rays_scalar, valid_scalar, _ = cam.unproject(uv, jacobians=True)
    assert np.array_equal(valid, valid_scalar)
    assert np.array_equal(rays, rays_scalar, equal_nan=True)
    assert np.isnan(rays[~valid]).all() and np.isfinite(rays[valid]).all()
