"""The batch calls run conica/batch.hpp: vector kernels (AVX-512, AVX2 or
NEON, whichever this CPU has; every model both ways but the splined EUCM)
and the scalar model for the rest. They
must give the scalar model's results bit for bit, but for the pixels and
rays of the kernels with a vector atan2, sin or cos (KB4 and FOV), which
must lie within the bounds stated in docs/benchmarks.md (batch_bounds.py;
their valid flags are exact): the calls with jacobians=True run the scalar
model on every row, so the two are compared, for every model and every
instruction set available here (forced with conica._core.set_batch_isa), on
batches that are not a multiple of any lane count, that mix valid, invalid
and non-finite rows, and that are large enough to be split across threads."""

from __future__ import annotations

import numpy as np
import pytest
from batch_bounds import pixels_match, rays_match
from camera_samples import MODEL_FIXTURES, samples_of
from sampling import plane_pixels, sphere_directions

import conica
from conica import _core

ISAS = _core.available_batch_isas()
BATCH_SIZES = [1, 7, 9, 17, 1003, 70_001]  # below, at and past every lane count; past the threading threshold
SAMPLES = [(model, sample_id) for model in MODEL_FIXTURES for sample_id in samples_of(model)]


@pytest.fixture
def restore_isa():
    """The instruction set in use before the test, restored after it."""
    before = _core.batch_isa()
    yield
    _core.set_batch_isa(before)


def _mixed_points(n: int, rng: np.random.Generator) -> np.ndarray:
    """Directions over the whole sphere (some behind every model's limit) at
    random depths, with NaN, infinite and zero rows among them."""
    X = sphere_directions(n) * rng.uniform(0.1, 100.0, size=(n, 1))
    X[rng.random(n) < 0.02] = np.nan
    X[rng.random(n) < 0.02, 0] = np.inf
    X[rng.random(n) < 0.01] = 0.0
    return np.ascontiguousarray(X)


def _mixed_pixels(cam, n: int, rng: np.random.Generator) -> np.ndarray:
    """Pixels over and past the image (past the unprojection's radius where a model has one), with NaN rows."""
    width, height = cam.size
    uv = np.column_stack([rng.uniform(-width, 2 * width, n), rng.uniform(-height, 2 * height, n)])
    uv[: min(n, 64)] = plane_pixels(cam, azimuths=8)[: min(n, 64)]
    uv[rng.random(n) < 0.02] = np.nan
    return np.ascontiguousarray(uv)


VECTORISED = ("eucm", "eucmt", "ucm", "ds", "fov", "ucmd", "pinhole", "kb4")  # both ways (conica/batch/kernels.inc)


def _isas(model: str) -> list[str]:
    """Every ISA for the models with kernels; eucm_spline runs its scalar loop under any, so the default only."""
    return ISAS if model in VECTORISED else [_core.batch_isa()]


def _sizes(model: str, sample_id: str) -> list[int]:
    """Every size for a model's first sample; the threaded size once per model (it tests the split, not the camera)."""
    return BATCH_SIZES if sample_id == next(iter(samples_of(model))) else BATCH_SIZES[:-1]


@pytest.mark.parametrize("model, sample_id", SAMPLES)
def test_batch_project_is_the_scalar_model(model, sample_id, restore_isa):
    cam = samples_of(model)[sample_id].camera()
    for isa, n in [(isa, n) for isa in _isas(model) for n in _sizes(model, sample_id)]:
        _core.set_batch_isa(isa)
        X = _mixed_points(n, np.random.default_rng(n))
        uv, valid = cam.project(X)
        uv_scalar, valid_scalar, _, _ = cam.project(X, jacobians=True)
        assert np.array_equal(valid, valid_scalar), (isa, n)
        assert pixels_match(cam, uv, uv_scalar), (isa, n)
        assert np.isnan(uv[~valid]).all() and np.isfinite(uv[valid]).all()


@pytest.mark.parametrize("model, sample_id", SAMPLES)
def test_batch_unproject_is_the_scalar_model(model, sample_id, restore_isa):
    cam = samples_of(model)[sample_id].camera()
    for isa, n in [(isa, n) for isa in _isas(model) for n in _sizes(model, sample_id)]:
        _core.set_batch_isa(isa)
        uv = _mixed_pixels(cam, n, np.random.default_rng(n))
        rays, valid = cam.unproject(uv)
        rays_scalar, valid_scalar, _ = cam.unproject(uv, jacobians=True)
        assert np.array_equal(valid, valid_scalar), (isa, n)
        assert rays_match(cam, rays, rays_scalar), (isa, n)
        assert np.isnan(rays[~valid]).all() and np.isfinite(rays[valid]).all()


def _crossing(f, a: float, b: float) -> list:
    """Where f changes sign between a and b (either order) from f > 0 to f <= 0:
    the adjacent doubles lo, hi with f(lo) > 0 >= f(hi) (bisection) and the 4
    doubles either side of each; [] where f(a), f(b) do not bracket a change."""
    if f(b) > 0:
        a, b = b, a
    if not (f(a) > 0 >= f(b)):
        return []
    mid = a + (b - a) / 2
    while mid not in (a, b):
        a, b = (mid, b) if f(mid) > 0 else (a, mid)
        mid = a + (b - a) / 2
    out = []
    for x in (a, b):
        for direction in (np.inf, -np.inf):
            step = x
            for _ in range(4):
                step = float(np.nextafter(step, direction))
                out.append(step)
        out.append(x)
    return out


TILTED_EUCMT = [sample_id for sample_id, s in samples_of("eucmt").items() if s.params["t2"] != 0]


@pytest.mark.parametrize("sample_id", TILTED_EUCMT)
def test_eucmt_rows_either_side_of_the_tilt_edge_are_the_scalar_model(sample_id, restore_isa):
    """EUCMT's validity ends past EUCM's where D = 1 + t2 mx - t1 my = 0, m
    EUCM's normalised point, and its inverse's where det = 1 - t2 a + t1 (1 -
    t2^2) b = 0, (a, b) = K^-1 p (models/eucmt.hpp; written out here only to
    place the rows): pixels crossing det = 0 along u on the row v = v0, and
    points crossing D = 0 along x in the plane through the ray of the line's
    point with my = 0 (where EUCM lifts it), at depths 1 and 1e3."""
    sample = samples_of("eucmt")[sample_id]
    cam = sample.camera()
    fu, fv, u0, v0, alpha, beta, t1, t2 = (sample.params[k] for k in conica.MODELS["eucmt"].param_names)

    def det(u: float) -> float:
        return 1 - t2 * ((u - u0) / fu) + t1 * (1 - t2 * t2) * ((v0 - v0) / fv)

    u, du = u0 + fu / t2, 1e-6 * (abs(u0 + fu / t2) + fu)
    uv = np.array([[w, v0] for w in _crossing(det, u - du, u + du)])
    unit = conica.EUCM(fu=1.0, fv=1.0, u0=0.0, v0=0.0, alpha=alpha, beta=beta)
    ray = unit.unproject(np.array([[-1 / t2, 0.0]]), jacobians=True)[0][0]

    def D(x: float) -> float:
        m, valid, _, _ = unit.project(np.array([[x, ray[1], ray[2]]]), jacobians=True)
        return 1 + t2 * m[0, 0] - t1 * m[0, 1] if valid[0] else np.nan

    dx = 1e-6 * (abs(ray[0]) + 1)
    xs = _crossing(D, ray[0] - dx, ray[0] + dx) if np.isfinite(ray[0]) else []
    X = np.array([[depth * x, depth * ray[1], depth * ray[2]] for depth in (1.0, 1e3) for x in xs]).reshape(-1, 3)
    assert len(uv) == 18
    if len(X):  # the points straddle D = 0: valid on one side, not on the other
        valid_scalar = cam.project(X, jacobians=True)[1]
        assert valid_scalar.any() and not valid_scalar.all()
    for isa in ISAS:
        _core.set_batch_isa(isa)
        rays, valid = cam.unproject(uv)
        rays_scalar, valid_scalar, _ = cam.unproject(uv, jacobians=True)
        assert np.array_equal(valid, valid_scalar) and rays_match(cam, rays, rays_scalar), isa
        if len(X):
            pixels, valid = cam.project(X)
            pixels_scalar, valid_scalar, _, _ = cam.project(X, jacobians=True)
            assert np.array_equal(valid, valid_scalar) and pixels_match(cam, pixels, pixels_scalar), isa


def test_the_isa_switch_names_and_refuses(restore_isa):
    assert ISAS[0] == "scalar"
    assert _core.batch_isa() in ISAS
    with pytest.raises(ValueError, match="not one of"):
        _core.set_batch_isa("sse9")
    unavailable = [name for name in ("avx2", "avx512", "neon") if name not in ISAS]
    before = _core.batch_isa()
    for name in unavailable:
        with pytest.raises(ValueError, match="not available"):
            _core.set_batch_isa(name)
    assert _core.batch_isa() == before
