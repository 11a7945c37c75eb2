"""EUCM with two tangential (sensor-tilt) terms (``eucmt``, issue 15;
cpp/include/conica/models/eucmt.hpp) calibrated on renders through a known
tilted EUCM: it recovers t1, t2 within their uncertainty, and EUCM, which
cannot express the tilt, lands clearly farther from the truth."""

from __future__ import annotations

import numpy as np
import pytest
from calib_synthetic import covered_error, make_observations

from conica import MODELS, Checkerboard
from conica.calib.calibrate import calibrate_observations

BOARD = Checkerboard(9, 6, 0.03)
#: A wide EUCM (about 190 deg across) behind a sensor tilted by t1, t2 of
#: 5e-3, the size that opencv_fisheye_stereo_jy/left needs (docs/calibration.md,
#: "What UCM-D's tangential terms capture").
TILTED = MODELS["eucmt"].from_params([420.0, 421.0, 640.0, 480.0, 0.62, 1.1, 0.005, -0.005], size=(1280, 960))
#: Corner noise per axis: a good detector's (docs/results.md: 0.05-0.09 px mean error on renders).
NOISE_PX = 0.1


@pytest.fixture(scope="module")
def tilted_fits():
    obs, _ = make_observations(TILTED, BOARD, np.linspace(0, 70, 30), seed=23, noise_px=NOISE_PX, distance=0.3)
    return {m: calibrate_observations(obs, m, log=lambda s: None) for m in ("eucm", "eucmt")}


def test_the_tilt_terms_are_recovered_within_their_uncertainty(tilted_fits):
    result = tilted_fits["eucmt"]
    assert not result.held, result.held  # the solve converged with t1, t2 free
    found, truth = result.camera.params_dict(), TILTED.params_dict()
    for name in ("t1", "t2"):
        sigma = result.stddev[name]
        assert 0 < sigma < abs(truth[name]) / 5, (name, sigma)  # the data determine the tilt
        assert abs(found[name] - truth[name]) < 4 * sigma, (name, found[name], truth[name], sigma)


def test_eucm_cannot_express_the_tilt(tilted_fits):
    error = {m: covered_error(TILTED, f) for m, f in tilted_fits.items()}
    # Measured (seed 23, 26 views kept): EUCMT 0.19 px from the truth (mostly a focal length 0.25 px
    # short, which trades with the solved bow), EUCM 2.10 px.
    assert error["eucmt"] < 0.3, error
    assert error["eucm"] > 1.0 and error["eucm"] > 5 * error["eucmt"], error
    assert tilted_fits["eucmt"].rms_px < tilted_fits["eucm"].rms_px
