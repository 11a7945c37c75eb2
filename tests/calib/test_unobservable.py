"""A parameter the views do not determine is held at its start and reported.

UCM-D over a narrow field (its header's kHeldIfUnobservable): xi and k1 both
set the theta^2 term of the projection, so xi, the focal length and k1..k3
trade off and the solve drifts or stops anywhere along the valley. The truth
here is a UCM camera (UCM-D with no distortion), seen near its axis only.
"""

from __future__ import annotations

import numpy as np
import pytest
from calib_data import shared_data
from calib_synthetic import make_observations

import conica
from conica import Checkerboard
from conica.calib.calibrate import calibrate_observations, load_observations
from conica.calib.compare import compare_models
from conica.calib.fit import Fit
from conica.calib.seeds import undetermined

BOARD = Checkerboard(8, 5, 0.03)


def narrow_ucm() -> conica.UCM:
    """A UCM lens seen over its central 20 degrees: f 800 px (as EUCM), xi 3.5."""
    return conica.UCM(fu=800 * 4.5, fv=800 * 4.5, u0=512, v0=384, xi=3.5, size=(1024, 768))


def fit_of(camera, converged=True, covariance=None, message="ok") -> Fit:
    n = len(camera.params)
    return Fit(camera=camera, poses=np.zeros((0, 7)), residuals=np.zeros((0, 2)), status=np.zeros(0, np.uint8),
               frame_rejected=[], threshold_px=1.0, rounds=1, solve_s=0.0, converged=converged, message="",
               iterations=101 if not converged else 5,
               covariance=np.eye(n) if covariance is None and message == "ok" else covariance,
               covariance_message=message)


def ucmd(xi: float) -> conica.UCMD:
    return conica.UCMD(fu=1000, fv=1000, u0=512, v0=384, xi=xi, k1=0, k2=0, k3=0, k4=0, k5=0, size=(1024, 768))


def test_ucmd_declares_xi_eucmt_its_tilt_and_the_others_nothing():
    assert conica.UCMD.held_if_unobservable == ("xi",)
    assert conica.EUCMT.held_if_unobservable == ("t1", "t2")
    assert all(not cls.held_if_unobservable for name, cls in conica.MODELS.items() if name not in ("ucmd", "eucmt"))


def test_a_tilt_the_views_do_not_tell_from_zero_is_held():
    eucmt = conica.EUCMT(fu=500, fv=500, u0=512, v0=384, alpha=0.6, beta=1.0, t1=4e-3, t2=-2e-4, size=(1024, 768))
    cov = np.diag([1.0, 1, 1, 1, 1, 1, 2.6e-4 ** 2, 2.3e-4 ** 2])  # sd(t1) 2.6e-4 < 4e-3; sd(t2) 2.3e-4 > 2e-4
    assert list(undetermined(fit_of(eucmt, covariance=cov), ())) == ["t2"]


def test_each_symptom_of_an_undetermined_xi_is_named():
    cov = np.diag([1.0, 1, 1, 1, 2.0 ** 2, 1, 1, 1, 1, 1])  # sd(xi) = 2
    assert "did not converge in 101 iterations" in undetermined(fit_of(ucmd(1.5), converged=False), ())["xi"]
    rank = "the Jacobian is rank deficient: some free intrinsics are not observable"
    assert undetermined(fit_of(ucmd(1.5), covariance=None, message=rank), ()) == {"xi": rank}
    assert "do not determine it" in undetermined(fit_of(ucmd(1.5), covariance=cov), ())["xi"]
    assert undetermined(fit_of(ucmd(2.5), covariance=cov), ()) == {}  # sd 2 < xi 2.5: determined
    assert undetermined(fit_of(ucmd(1.5), converged=False), ("xi",)) == {}  # already fixed
    eucm = conica.EUCM(fu=500, fv=500, u0=512, v0=384, alpha=0.6, beta=1.0, size=(1024, 768))
    assert undetermined(fit_of(eucm, converged=False), ()) == {}  # EUCM holds nothing


def test_ucmd_over_a_narrow_field_holds_xi_and_fits_the_lens():
    truth = narrow_ucm()
    obs, _ = make_observations(truth, BOARD, np.linspace(0, 20, 20), seed=1, noise_px=0.2, distance=0.6)
    result = calibrate_observations(obs, "ucmd")
    assert set(result.held) == {"xi"}
    assert "xi" in result.fixed and result.stddev["xi"] == 0.0
    assert result.held["xi"].startswith("held at ")
    # Any camera along the valley projects the covered field alike: against
    # UCM (the true model) calibrated on the same corners, after the rotation
    # that best aligns their rays (a common rotation of every board pose
    # moves the principal point freely over a narrow field), over the pixels
    # the corners span.
    ucm = calibrate_observations(obs, "ucm")
    assert result.rms_px <= ucm.rms_px + 1e-6  # UCM-D contains UCM
    # 0.3 px: corner noise 0.2 px per axis, of which UCM-D's five extra
    # distortion terms fit a part that UCM cannot.
    assert max_difference_after_rotation(result.camera, ucm.camera, obs) < 0.3
    assert result.rms_px < 0.35  # noise 0.2 px per axis: an RMS norm of about 0.28


def max_difference_after_rotation(a, b, obs) -> float:
    """The largest pixel difference between cameras ``a`` and ``b`` over the
    observed corners' pixels, after the rotation (Kabsch) that best maps
    ``b``'s rays onto ``a``'s."""
    uv = np.concatenate([f.corners_px for f in obs.frames])
    ra, ok_a = a.unproject(uv)
    rb, ok_b = b.unproject(uv)
    assert ok_a.all() and ok_b.all()
    u, _, vt = np.linalg.svd(ra.T @ rb)
    R = u @ np.diag([1.0, 1.0, np.linalg.det(u @ vt)]) @ vt
    got, ok = a.project(rb @ R.T)
    assert ok.all()
    return float(np.max(np.linalg.norm(got - uv, axis=1)))

def test_a_wide_field_determines_xi():
    """A fisheye seen out to 85 degrees from its axis (f 200 px as EUCM, xi 2)."""
    truth = conica.UCM(fu=200 * 3, fv=200 * 3, u0=512, v0=384, xi=2.0, size=(1024, 768))
    obs, _ = make_observations(truth, BOARD, np.linspace(0, 85, 24), seed=2, noise_px=0.2, distance=0.25)
    result = calibrate_observations(obs, "ucmd")
    assert result.held == {} and "xi" not in result.fixed
    assert abs(result.camera.params_dict()["xi"] - 2.0) < 3 * result.stddev["xi"] < 0.2


@pytest.mark.slow
def test_ucmd_fills_its_row_on_scaramuzza_ladybug():
    """The set on which UCM-D's xi reached 81 and fu 45000 px without
    converging (docs/calibration.md): now a row, with xi held."""
    data = shared_data()
    if data is None:
        pytest.skip("shared data not found")
    files = sorted((data / "ocamcalib/scaramuzza_ladybug").glob("*.jpg"))
    obs = load_observations(files, Checkerboard(5, 8, 0.030), quiet=True, log=lambda m: None)
    rows = {r["model"]: r for r in compare_models(obs, ("ucm", "ucmd"), folds=2)}
    assert "error" not in rows["ucmd"] and "cv_error" not in rows["ucmd"], rows["ucmd"]
    assert "xi" in rows["ucmd"]["held"]
    assert rows["ucmd"]["rms_px"] <= rows["ucm"]["rms_px"] + 1e-9  # UCM-D contains UCM
