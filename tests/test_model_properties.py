"""Properties every registered camera model must have (issue 2, "what it must
show"): round trips over the whole valid domain, invalid points flagged and
NaN, analytic Jacobians against central differences, batch shapes, and
construction errors. Parametrised over every sample of camera_samples.py and
every model of conica.MODELS, so a newly registered model is covered."""

from __future__ import annotations

import math
import re
from pathlib import Path

import finite_differences as fd
import numpy as np
import pytest
from batch_bounds import pixels_match, rays_match
from camera_samples import COMMON_OUT_OF_DOMAIN, MODEL_FIXTURES, OUT_OF_DOMAIN, SAMPLES, samples_of
from hypothesis import given, settings
from hypothesis.extra import numpy as hnp
from sampling import direction, interior_directions, plane_pixels, ray_angle, sphere_directions

import conica

EPS = np.finfo(float).eps
N_DIRECTIONS = 40_000  # about 1 direction per 0.3 square degrees of the sphere
# Central differences, the Jacobian tests and the round trip stay this far
# (radians) inside the outer boundary of the valid domain: a step must not
# cross it, and at a fold the inverse loses all precision.
FOLD_MARGIN = 1e-3
# A ray recovered from its pixel: closed forms reach ~1e-13 here, iterative
# inverses converge to 1e-10 px (ARCHITECTURE.md), ~1e-12 rad at f >= 100 px.
RAY_TOL = 1e-9
# A pixel recovered from its ray: 1e-9 px near the image, and relative to the
# distance from the principal point far out (pixels 1e3 focal lengths out sit
# next to the asymptote, where the ray's rounding moves them by ~1e-11 r).
PIXEL_ATOL, PIXEL_RTOL = 1e-9, 1e-10
JACOBIAN_RTOL = 1e-6  # issue 2: analytic vs central differences
REL_STEP_X = 1e-6  # of |X|
STEP_PX = 1e-3  # unprojection steps: iterative inverses are exact to 1e-10 px only
REL_STEP_PARAMS = 1e-6  # of max(1, |p|), or less: see finite_differences.d_uv_d_params
ROUNDING_ULPS = 64  # rounding noise of one model evaluation, in ulps of its output
# Where a model's formula cancels, its rounding noise is measured instead: the
# spread of one pixel computed from X scaled by these factors, times this
# (a Richardson-refined central difference triples the noise of its terms).
NOISE_SCALES = (0.55, 0.7, 1.3, 3.1)
NOISE_SPREAD_FACTOR = 16
ITERATIVE_TOL_PX = 1e-10  # the convergence target of iterative unprojection


def _expand_ranges(word: str) -> list:
    """``du_{0..1}_{0..2}`` -> du_0_0 du_0_1 du_0_2 du_1_0 ... (the first range outer)."""
    match = re.search(r"\{(\d+)\.\.(\d+)\}", word)
    if not match:
        return [word]
    return [expanded for i in range(int(match[1]), int(match[2]) + 1)
            for expanded in _expand_ranges(word[:match.start()] + str(i) + word[match.end():])]


def _conventions_parameter_table() -> dict:
    """docs/conventions.md's parameter table: model -> its parameters in order
    (the words before any parenthesis in the row, ``{a..b}`` ranges expanded)."""
    text = (Path(__file__).resolve().parents[1] / "docs" / "conventions.md").read_text()
    section = text.split("\n## Parameters\n", 1)[1].split("\n## ", 1)[0]
    return {m: [n for word in names.split() for n in _expand_ranges(word)]
            for m, names in re.findall(r"^\| `(\w+)` \| ([^|(]+)", section, re.M)}


#: The models whose fits are not capped short of 90 deg: they see past it.
MODELS_PAST_90 = [m for m, cls in conica.MODELS.items() if cls.max_fit_angle > math.pi / 2]


def _past_90(directions: np.ndarray) -> int:
    return int(np.count_nonzero(directions[:, 2] < 0))


def test_every_model_has_a_sample(model):
    assert samples_of(model), f"model {model!r} has no sample in tests/fixtures/models.json: add one"


def test_the_fixture_file_holds_registered_models_only():
    assert set(MODEL_FIXTURES) == set(conica.MODELS)


@pytest.mark.parametrize("model", MODELS_PAST_90)
def test_models_that_see_behind_have_a_sample_that_does(model):
    assert any(s.past_90 for s in samples_of(model).values())


def test_param_order_follows_the_conventions(model):
    table = _conventions_parameter_table()
    assert model in table, f"docs/conventions.md's parameter table has no row for {model!r}"
    assert list(conica.MODELS[model].param_names) == table[model]
    assert conica.MODELS[model].model == model


def test_sample_sees_past_90_exactly_when_declared(sample):
    rays = sphere_directions(N_DIRECTIONS)
    _, valid = sample.camera().project(rays)
    assert (_past_90(rays[valid]) > 0) == sample.past_90


def test_every_projected_ray_unprojects(sample):
    cam = sample.camera()
    uv, valid = cam.project(sphere_directions(N_DIRECTIONS))
    _, back = cam.unproject(uv[valid])
    assert back.all(), f"{np.count_nonzero(~back)} of {len(back)} projected pixels do not unproject"


def test_project_then_unproject_returns_the_ray(sample):
    cam = sample.camera()
    rays = interior_directions(cam, N_DIRECTIONS, FOLD_MARGIN)
    uv, _ = cam.project(rays)
    back, ok = cam.unproject(uv)  # where not ok: test_every_projected_ray_unprojects's failure
    err = np.linalg.norm(back[ok] - rays[ok], axis=1)
    worst = int(np.argmax(err))
    assert err.max() <= RAY_TOL, f"ray {rays[ok][worst]} came back as {back[ok][worst]}"
    assert (_past_90(rays[ok]) > 0) == sample.past_90


def test_projection_depends_on_the_direction_only(sample):
    cam = sample.camera()
    rays = interior_directions(cam, 4000, FOLD_MARGIN)
    depth = np.random.default_rng(7).uniform(-3, 3, len(rays))  # scales 1e-3 .. 1e3
    uv, valid = cam.project(rays)
    scaled, scaled_valid = cam.project(rays * 10.0 ** depth[:, None])
    assert np.array_equal(valid, scaled_valid)
    np.testing.assert_allclose(scaled, uv, rtol=1e-12, atol=1e-9)


def test_every_unprojected_pixel_projects(sample):
    cam = sample.camera()
    rays, valid = cam.unproject(plane_pixels(cam))
    _, back = cam.project(rays[valid])
    bad = rays[valid][~back]
    assert back.all(), (f"{len(bad)} unprojected rays do not project, at "
                        f"{np.degrees(ray_angle(bad)).min():.3f}..{np.degrees(ray_angle(bad)).max():.3f} deg")


def test_unproject_then_project_returns_the_pixel(sample):
    cam = sample.camera()
    pixels = plane_pixels(cam)
    rays, valid = cam.unproject(pixels)
    assert valid.any()
    np.testing.assert_allclose(np.linalg.norm(rays[valid], axis=1), 1.0, rtol=0, atol=4 * EPS)
    uv, ok = cam.project(rays[valid])
    from_centre = np.linalg.norm(pixels[valid] - cam.params[2:4], axis=1)
    err = np.linalg.norm(uv - pixels[valid], axis=1)
    tol = PIXEL_ATOL + PIXEL_RTOL * from_centre
    assert not (err[ok] > tol[ok]).any(), f"worst pixel error {np.max(err[ok] / tol[ok]):.3g} x tolerance"
    assert (_past_90(rays[valid][ok]) > 0) == sample.past_90


def test_optical_axis_is_the_principal_point(sample):
    cam = sample.camera()
    for scale in (1e-3, 1.0, 1e3):
        uv, valid = cam.project(np.array([0.0, 0.0, scale]))
        assert valid and np.array_equal(uv, cam.params[2:4])
    ray, valid = cam.unproject(cam.params[2:4])
    assert valid
    np.testing.assert_allclose(ray, [0.0, 0.0, 1.0], rtol=0, atol=4 * EPS)


def test_invalid_points_are_flagged_and_nan(sample):
    cam = sample.camera()
    X = np.concatenate([sphere_directions(N_DIRECTIONS), [[0.0, 0.0, 0.0], [0.0, 0.0, -1.0]]])
    uv, valid, d_x, d_p = cam.project(X, jacobians=True)
    assert not valid[-2], "the origin has no direction"
    assert np.isnan(uv[~valid]).all() and np.isfinite(uv[valid]).all()
    assert np.isnan(d_x[~valid]).all() and np.isnan(d_p[~valid]).all()
    uv_plain, valid_plain = cam.project(X)
    assert np.array_equal(valid_plain, valid)


def test_pixels_without_a_ray_are_flagged_and_nan(sample):
    cam = sample.camera()
    rays, valid, d_ray = cam.unproject(plane_pixels(cam), jacobians=True)
    assert np.isnan(rays[~valid]).all() and np.isfinite(rays[valid]).all()
    assert np.isnan(d_ray[~valid]).all()


NAN, INF = math.nan, math.inf
NON_FINITE_POINTS = np.array([[NAN, NAN, NAN], [NAN, 0, 1], [0, NAN, 1], [0, 0, NAN], [INF, 0, 1], [0, INF, 1],
                              [-INF, 0, 1], [INF, INF, INF], [1, 1, -INF], [0, 0, INF]])
NON_FINITE_PIXELS = np.array([[NAN, NAN], [NAN, 1], [1, NAN], [INF, 0], [0, INF], [-INF, -INF], [1e300, 1e300]])


def test_non_finite_points_are_invalid_or_project_finitely(sample):
    # NaN marks a missing detection, inf a point at infinity: flagged invalid
    # (NaN pixel), or, where the model resolves the direction, a finite pixel.
    uv, valid = sample.camera().project(NON_FINITE_POINTS)
    assert np.isfinite(uv[valid]).all() and np.isnan(uv[~valid]).all()
    assert not valid[np.isnan(NON_FINITE_POINTS).any(axis=1)].any()


def test_non_finite_pixels_are_invalid_or_unproject_finitely(sample):
    rays, valid = sample.camera().unproject(NON_FINITE_PIXELS)
    assert np.isfinite(rays[valid]).all() and np.isnan(rays[~valid]).all()
    assert not valid[np.isnan(NON_FINITE_PIXELS).any(axis=1)].any()


@pytest.mark.parametrize("sample_id", ["pinhole-plain", "pinhole-rational", "eucm-alpha0", "ucm-xi0"])
def test_perspective_models_reject_rays_at_and_behind_90(sample_id):
    cam = SAMPLES[sample_id].camera()
    _, valid = cam.project(np.array([[1.0, 0.0, 0.0], [0.0, 1.0, -1e-9], [0.6, 0.8, -1.0], [0.0, 0.0, -1.0]]))
    assert not valid.any()


@pytest.mark.parametrize("sample_id", [k for k in SAMPLES if SAMPLES[k].model == "ucm"])
def test_ucm_boundary(sample_id):
    # Eq. 6: the ray projects through (0, 0, -xi) onto the unit sphere while
    # z + xi |X| > 0, i.e. cos(theta) > -xi; for xi > 1 the image folds back
    # at the tangent from (0, 0, -xi), cos(theta) = -1 / xi.
    cam = SAMPLES[sample_id].camera()
    xi = cam.params[4]
    limit = math.acos(max(-1.0, -xi if xi <= 1 else -1 / xi))
    if limit >= math.pi:
        pytest.skip("no boundary short of straight back")
    _, valid = cam.project(direction([limit - 1e-9, limit + 1e-9], [0.5, 0.5]))
    assert valid.tolist() == [True, False]


@pytest.mark.parametrize("sample_id", [k for k in SAMPLES if SAMPLES[k].model == "ds"])
def test_double_sphere_boundary(sample_id):
    # DS (Usenko et al. 2018): the second projection is EUCM's eq. 11 with
    # beta = 1 on (x, y, zeta), zeta = xi |X| + z, valid while
    # zeta > -w1 d2, w1 = alpha / (1 - alpha) (alpha <= 0.5) or
    # (1 - alpha) / alpha. On the unit sphere (z = cos theta) the boundary
    # zeta = -w1 d2 squares to z^2 + 2 xi (1 - w1^2) z + xi^2 - w1^2 (1 + xi^2) = 0,
    # root with xi + z < 0. (The DS paper's z > -w2 |X| is stricter for xi != 0.)
    cam = SAMPLES[sample_id].camera()
    xi, alpha = cam.params[4:6]
    w1 = alpha / (1 - alpha) if alpha <= 0.5 else (1 - alpha) / alpha
    b = xi * (1 - w1 * w1)
    z = -b - math.sqrt(b * b - xi * xi + w1 * w1 * (1 + xi * xi))
    limit = math.acos(z)
    if limit >= math.pi:  # alpha = 0.5 (w1 = 1): only straight back is lost
        pytest.skip("no boundary short of straight back")
    _, valid = cam.project(direction([limit - 1e-9, limit + 1e-9], [1.0, 1.0]))
    assert valid.tolist() == [True, False]


def _interior_jacobian_points(cam: conica.CameraModel) -> np.ndarray:
    rays = interior_directions(cam, 3000, 10 * FOLD_MARGIN)
    scale = 10.0 ** np.random.default_rng(11).uniform(-1, 1, len(rays))  # Jacobians depend on |X|
    return rays * scale[:, None]


def _projection_noise(cam, X: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Rounding noise of the pixels, per point, (n, 1, 1): ROUNDING_ULPS ulps of
    the pixel, or more where the model's formula cancels (UCM's z + xi |X|
    next to straight back at xi = 1, say): NOISE_SPREAD_FACTOR times the
    spread of the pixels of X scaled by factors that round it differently but
    keep its direction (every model depends on the direction only)."""
    spread = np.max([np.abs(cam.project(X * s)[0] - uv).max(axis=1) for s in NOISE_SCALES], axis=0)
    noise = np.maximum(ROUNDING_ULPS * EPS * np.abs(uv).max(axis=1), NOISE_SPREAD_FACTOR * spread)
    return noise[:, None, None]


def _check_d_uv_d_X(cam, X, uv, analytic):
    h = REL_STEP_X * np.linalg.norm(X, axis=1)[:, None, None]
    fd.assert_matches(analytic, fd.d_uv_d_X(cam, X, REL_STEP_X), JACOBIAN_RTOL, _projection_noise(cam, X, uv) / h,
                      "d_uv_d_X")


def _check_d_uv_d_params(cam, X, uv, analytic):
    numeric, h = fd.d_uv_d_params(cam, X, REL_STEP_PARAMS)
    fd.assert_matches(analytic, numeric, JACOBIAN_RTOL, _projection_noise(cam, X, uv) / h[:, None, :],
                      "d_uv_d_params")


def _check_d_ray_d_uv(cam, uv, analytic):
    # Ray noise: rounding, plus what an iterative inverse leaves (1e-10 px / f).
    noise = (ROUNDING_ULPS * EPS + ITERATIVE_TOL_PX / min(cam.params[0], cam.params[1])) / STEP_PX
    fd.assert_matches(analytic, fd.d_ray_d_uv(cam, uv, STEP_PX), JACOBIAN_RTOL, np.full((len(uv), 1, 1), noise),
                      "d_ray_d_uv")


def test_d_uv_d_X_matches_central_differences(sample):
    cam = sample.camera()
    X = _interior_jacobian_points(cam)
    uv, valid, d_uv_d_X, _ = cam.project(X, jacobians=True)
    assert valid.all()
    _check_d_uv_d_X(cam, X, uv, d_uv_d_X)


def test_d_uv_d_params_matches_differences(sample):
    cam = sample.camera()
    X = _interior_jacobian_points(cam)
    uv, valid, _, d_uv_d_params = cam.project(X, jacobians=True)
    assert valid.all()
    _check_d_uv_d_params(cam, X, uv, d_uv_d_params)


def test_d_ray_d_uv_matches_central_differences(sample):
    cam = sample.camera()
    # Pixels of rays well inside the domain: d_ray_d_uv grows without bound
    # at the image-circle edge (the sqrt of eq. 37-38 for EUCM).
    uv, _ = cam.project(interior_directions(cam, 3000, 50 * FOLD_MARGIN))
    _, ok, d_ray_d_uv = cam.unproject(uv, jacobians=True)
    assert ok.mean() > 0.9  # the rest is test_every_projected_ray_unprojects's failure
    _check_d_ray_d_uv(cam, uv[ok], d_ray_d_uv[ok])


# On the optical axis (r = 0), next to it, and on either side of r / z = 0.01,
# where KannalaBrandt4 switches from closed forms to Taylor series.
NEAR_AXIS = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 0.1], [1e-9, 0.0, 1.0], [1e-5, -2e-5, 1.0],
                      [0.01 * (1 - 1e-9), 0.0, 1.0], [0.01 * (1 + 1e-9), 0.0, 1.0], [0.0, -0.01, 1.0]])


def test_jacobians_on_and_near_the_optical_axis(sample):
    cam = sample.camera()
    uv, valid, d_uv_d_X, d_uv_d_params = cam.project(NEAR_AXIS, jacobians=True)
    assert valid.all()
    _check_d_uv_d_X(cam, NEAR_AXIS, uv, d_uv_d_X)
    _check_d_uv_d_params(cam, NEAR_AXIS, uv, d_uv_d_params)
    _, ok, d_ray_d_uv = cam.unproject(uv, jacobians=True)
    assert ok.all()
    _check_d_ray_d_uv(cam, uv, d_ray_d_uv)


def test_jacobians_do_not_change_the_results(sample):
    cam = sample.camera()
    X = sphere_directions(2000)
    uv, valid = cam.project(X)
    uv_j, valid_j, _, _ = cam.project(X, jacobians=True)
    assert np.array_equal(valid, valid_j) and pixels_match(cam, uv, uv_j)  # bit for bit but where batch_bounds says
    rays, ok = cam.unproject(plane_pixels(cam, azimuths=8))
    rays_j, ok_j, _ = cam.unproject(plane_pixels(cam, azimuths=8), jacobians=True)
    assert np.array_equal(ok, ok_j) and rays_match(cam, rays, rays_j)


@settings(max_examples=30, derandomize=True, deadline=None, database=None)
@given(lead=hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=4))
def test_batches_keep_their_leading_shape(lead):
    for model in conica.MODELS:
        cam = next(iter(samples_of(model).values())).camera()
        n = len(cam.param_names)
        X = sphere_directions(max(1, math.prod(lead)))[: math.prod(lead)].reshape(lead + (3,))
        uv, valid, d_x, d_p = cam.project(X, jacobians=True)
        assert (uv.shape, valid.shape, d_x.shape, d_p.shape) == (lead + (2,), lead, lead + (2, 3), lead + (2, n))
        flat_uv, flat_valid = cam.project(X.reshape(-1, 3))
        assert pixels_match(cam, flat_uv, uv.reshape(-1, 2))
        assert np.array_equal(valid.reshape(-1), flat_valid)
        rays, ok, d_r = cam.unproject(np.nan_to_num(uv, nan=0.0), jacobians=True)
        assert (rays.shape, ok.shape, d_r.shape) == (lead + (3,), lead, lead + (3, 2))


def test_batch_of_4_by_5(model):
    cam = next(iter(samples_of(model).values())).camera()
    X = sphere_directions(20).reshape(4, 5, 3)
    uv, valid = cam.project(X)
    assert uv.shape == (4, 5, 2) and valid.shape == (4, 5) and valid.dtype == bool
    rays, ok = cam.unproject(np.nan_to_num(uv))
    assert rays.shape == (4, 5, 3) and ok.shape == (4, 5)


@pytest.mark.parametrize("shape", [(), (2,), (4,), (4, 2), (4, 5, 4), (3, 1)])
def test_project_rejects_points_of_the_wrong_shape(model, shape):
    cam = next(iter(samples_of(model).values())).camera()
    with pytest.raises(ValueError, match=re.escape("(..., 3)")):
        cam.project(np.zeros(shape))


@pytest.mark.parametrize("shape", [(), (3,), (4,), (4, 3), (4, 5, 1)])
def test_unproject_rejects_pixels_of_the_wrong_shape(model, shape):
    cam = next(iter(samples_of(model).values())).camera()
    with pytest.raises(ValueError, match=re.escape("(..., 2)")):
        cam.unproject(np.zeros(shape))


def _params_of(model):
    return dict(next(iter(samples_of(model).values())).params)


def test_construction_names_a_missing_parameter(model):
    for name in conica.MODELS[model].param_names:
        params = _params_of(model)
        del params[name]
        with pytest.raises(TypeError, match=rf"\b{name}\b"):
            conica.MODELS[model](**params, size=(640, 480))


def test_construction_names_an_unknown_parameter(model):
    with pytest.raises(TypeError, match=r"\bgamma\b"):
        conica.MODELS[model](**_params_of(model), gamma=0.5, size=(640, 480))


def test_every_model_has_out_of_domain_cases(model):
    assert OUT_OF_DOMAIN.get(model), f"model {model!r} has no out_of_domain values in tests/fixtures/models.json"


@pytest.mark.parametrize("model_name,name,value", [
    (m, n, v) for m in conica.MODELS for n, v in COMMON_OUT_OF_DOMAIN + OUT_OF_DOMAIN.get(m, [])])
def test_construction_names_the_out_of_domain_parameter(model_name, name, value):
    params = _params_of(model_name)
    params[name] = value
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        conica.MODELS[model_name](**params, size=(640, 480))
    cls = conica.MODELS[model_name]
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        cls.from_params([params[n] for n in cls.param_names])


def test_from_params_checks_the_count(model):
    cls = conica.MODELS[model]
    with pytest.raises(ValueError, match=str(len(cls.param_names))):
        cls.from_params(np.ones(len(cls.param_names) + 1))


@pytest.mark.parametrize("size", [(640,), (640, 0), (640.5, 480), (-1, 480)])
def test_construction_rejects_a_bad_size(size):
    with pytest.raises(ValueError, match="size"):
        conica.EUCM(**_params_of("eucm"), size=size)


def test_params_in_order_and_read_only(sample):
    cam = sample.camera()
    assert cam.params.tolist() == [sample.params[n] for n in cam.param_names]
    assert cam.size == sample.size
    with pytest.raises(ValueError):
        cam.params[0] = 1.0
    assert type(cam).from_params(cam.params, size=cam.size) == cam
