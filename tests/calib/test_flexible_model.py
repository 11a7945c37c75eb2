"""The splined model beside the parametric ones (issue 15 part 2,
cpp/include/conica/models/eucm_spline.hpp): EUCM plus a B-spline field over
the ray's direction, calibrated with its prior, more accurate than EUCM on a
lens that EUCM cannot express, and the closed-form EUCM it contains."""

from __future__ import annotations

import numpy as np
import pytest
from calib_synthetic import covered_error, make_observations

from conica import MODELS, Checkerboard
from conica.calib.calibrate import calibrate_observations
from conica.calib.initial import max_observed_angle

SPLINE = MODELS["eucm_spline"]
GRID = 12  # control values per axis (the header's kGrid; docs/conventions.md's parameter table says 0..11)
BOARD = Checkerboard(9, 6, 0.03)

#: A decentred lens: UCM-D (eq. 6-7) with tangential terms k4, k5 of the
#: size found on opencv_fisheye_stereo_jy/left (docs/calibration.md, "What
#: UCM-D's tangential terms capture"), 197 deg across. EUCM, UCM, DS and KB4
#: are symmetric about the axis and cannot express it.
DECENTRED = MODELS["ucmd"].from_params([420.0, 420.0, 640.0, 480.0, 0.9, -0.05, 0.01, 0.0, 0.004, -0.003],
                                       size=(1280, 960))
#: Corner noise per axis: a good detector's (docs/results.md: 0.05-0.09 px mean error on renders).
NOISE_PX = 0.1


def _field(values_u, values_v) -> np.ndarray:
    return np.concatenate([np.ravel(values_u), np.ravel(values_v)])


def test_with_no_field_it_is_the_eucm_camera():
    eucm = [420.0, 421.0, 640.5, 400.5, 0.62, 1.1]
    spline = SPLINE.from_params([*eucm, 1.6, *np.zeros(2 * GRID * GRID)])
    d = np.random.default_rng(3).normal(size=(500, 3))
    d[:, 2] = np.abs(d[:, 2]) + 0.2  # within 90 deg
    uv_spline, ok_spline = spline.project(d)
    uv_eucm, ok_eucm = MODELS["eucm"].from_params(eucm).project(d)
    angle = np.arccos(d[:, 2] / np.linalg.norm(d, axis=1))
    np.testing.assert_array_equal(ok_spline, ok_eucm & (angle <= 1.6 + 1e-12))
    np.testing.assert_array_equal(uv_spline[ok_spline], uv_eucm[ok_spline])


def test_its_validity_ends_at_theta_max():
    spline = SPLINE.from_params([420.0, 421.0, 640.5, 400.5, 0.62, 1.1, 1.0, *np.zeros(2 * GRID * GRID)])
    inside = [np.sin(0.999), 0.0, np.cos(0.999)]
    outside = [np.sin(1.001), 0.0, np.cos(1.001)]
    assert spline.project(np.array([inside, outside]))[1].tolist() == [True, False]


def test_the_prior_leaves_a_linear_field_to_its_magnitude_term():
    # Second differences of c_ij = a i + b j + e i j vanish (each is linear
    # along either axis), so only the magnitude rows see such a field.
    W = SPLINE.prior_jacobian()
    i, j = np.mgrid[0:GRID, 0:GRID]
    params = np.zeros(len(SPLINE.param_names))
    params[7:] = _field(0.3 * i - 0.2 * j + 0.05 * i * j, 0.1 * i + 0.4 * j)
    r = W @ params
    magnitude_rows = np.count_nonzero(np.count_nonzero(W, axis=1) == 1)
    assert magnitude_rows == 2 * GRID * GRID
    curvature = np.count_nonzero(W, axis=1) == 3
    assert curvature.sum() == 2 * 2 * (GRID - 2) * GRID
    np.testing.assert_allclose(r[curvature], 0.0, atol=1e-12)
    assert np.all(W[:, :7] == 0)  # the prior never touches EUCM's parameters or the field


def test_a_quadratic_field_costs_curvature():
    W = SPLINE.prior_jacobian()
    i, _ = np.mgrid[0:GRID, 0:GRID]
    params = np.zeros(len(SPLINE.param_names))
    params[7:] = _field(i ** 2.0, np.zeros((GRID, GRID)))
    curvature = np.count_nonzero(W, axis=1) == 3
    # Along I the second difference of I^2 is 2 at every interior value, along J zero.
    assert np.count_nonzero(np.abs(W[curvature] @ params) > 0) == (GRID - 2) * GRID


@pytest.fixture(scope="module")
def decentred_fits():
    obs, _ = make_observations(DECENTRED, BOARD, np.linspace(0, 70, 40), seed=11, noise_px=NOISE_PX, distance=0.3)
    fits = {m: calibrate_observations(obs, m, log=lambda s: None) for m in ("eucm", "eucm_spline")}
    return obs, fits


def test_on_a_lens_eucm_cannot_express_the_splined_model_is_5x_closer_to_the_truth(decentred_fits):
    # Issue 15: "the flexible model's error against the truth at least 5x below EUCM's".
    _, fits = decentred_fits
    error = {m: covered_error(DECENTRED, f) for m, f in fits.items()}
    assert error["eucm"] > 0.5, error  # the lens is out of EUCM's reach
    assert error["eucm_spline"] * 5 <= error["eucm"], error


def test_its_calibration_solves_the_field_and_holds_theta_max(decentred_fits):
    obs, fits = decentred_fits
    result = fits["eucm_spline"]
    assert tuple(result.fixed) == ("theta_max",)
    assert result.camera.params_dict()["theta_max"] >= max_observed_angle(DECENTRED, obs)
    assert np.abs(result.camera.params[7:]).max() > 0.1  # the field carries what EUCM cannot
    assert result.rms_px < fits["eucm"].rms_px
    assert result.rms_px < 1.2 * np.sqrt(2) * NOISE_PX  # about the noise of a residual's length
