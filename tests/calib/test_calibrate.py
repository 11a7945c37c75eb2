"""The pipeline on corners with a known truth (conica.calib.calibrate):
recovery of the true camera, honest standard deviations, outlier rejection.

Corners are projections of a 9 x 6 board through the 190° EUCM of
calib_synthetic.LENSES plus seeded Gaussian noise."""

from __future__ import annotations

import numpy as np
import pytest
from calib_synthetic import lens_observations

from conica import Checkerboard
from conica.calib.calibrate import calibrate_observations
from conica.calib.observations import Frame, Observations

BOARD = Checkerboard(9, 6, 0.04)
#: Exact corners: the solver stops when a step is 1e-10 of the parameters,
#: far below this.
EXACT_PX = 1e-6
MAX_SIGMAS = 4.0  # |error| / stddev above this fails (probability 6e-5 for Gaussian noise)
#: The residual standard deviation estimates the noise's: with ~1500
#: corners its relative error is about 2 %; the residuals are smaller than
#: the noise by the fraction of the data the fit absorbs (~7 %).
SIGMA_REL_TOL = 0.12


def rays_of(obs: Observations, camera) -> np.ndarray:
    _, _, uv = obs.flat()
    return camera.unproject(uv)[0]


def test_exact_corners_give_the_true_camera():
    cam, obs, _ = lens_observations("eucm190", seed=4, noise_px=0.0, board=BOARD)
    result = calibrate_observations(obs, "eucm")
    rays = rays_of(obs, cam)  # every direction the board covered, up to about 108°
    diff = np.abs(result.camera.project(rays)[0] - cam.project(rays)[0]).max()
    assert diff < EXACT_PX
    assert result.rms_px < EXACT_PX and result.outliers["corners"] == 0


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_noisy_corners_errors_are_within_the_reported_stddev(seed):
    noise = 0.5
    cam, obs, _ = lens_observations("eucm190", seed=seed, noise_px=noise, board=BOARD)
    result = calibrate_observations(obs, "eucm")
    z = np.array([(e - t) / result.stddev[n] for n, e, t in zip(cam.param_names, result.camera.params, cam.params)])
    assert np.abs(z).max() < MAX_SIGMAS, z
    assert abs(result.sigma_px[0] / noise - 1) < SIGMA_REL_TOL
    assert abs(result.sigma_px[1] / noise - 1) < SIGMA_REL_TOL
    assert result.frames_used == result.frames_total == len(obs.frames)


def test_stddev_is_neither_too_small_nor_too_large():
    # Over 6 seeds x 6 parameters the normalised errors must scatter like a
    # unit normal: their RMS in [0.6, 1.5] (a 2x wrong covariance scale fails).
    zs = []
    for seed in range(10, 16):
        cam, obs, _ = lens_observations("eucm190", seed=seed, noise_px=0.5, board=BOARD, views=20)
        result = calibrate_observations(obs, "eucm")
        zs += [(e - t) / result.stddev[n] for n, e, t in zip(cam.param_names, result.camera.params, cam.params)]
    assert 0.6 < np.sqrt(np.mean(np.square(zs))) < 1.5


def test_gross_corner_errors_are_rejected_and_reported():
    cam, obs, _ = lens_observations("eucm190", seed=5, noise_px=0.2, board=BOARD)
    rng = np.random.default_rng(7)
    moved = []
    for k in (2, 9, 15):
        j = int(rng.integers(0, BOARD.num_points))
        obs.frames[k].corners_px[j] += [15.0, -10.0]
        moved.append((obs.frames[k].name, j))
    result = calibrate_observations(obs, "eucm")
    outliers = {(name, pid) for name, pid, *_, status in result.residuals if status == "outlier"}
    assert set(moved) <= outliers
    assert result.outliers["corners"] == len(outliers) <= len(moved) + 2
    for name, e, t in zip(cam.param_names, result.camera.params, cam.params):
        assert abs(e - t) < MAX_SIGMAS * result.stddev[name], name


def test_a_frame_with_scrambled_ids_is_rejected_with_a_reason():
    cam, obs, _ = lens_observations("eucm190", seed=6, noise_px=0.2, board=BOARD)
    bad = obs.frames[4]
    rng = np.random.default_rng(8)
    obs.frames[4] = Frame(bad.name, bad.ids, bad.corners_px[rng.permutation(bad.ids.size)])
    result = calibrate_observations(obs, "eucm")
    assert result.frames_used == len(obs.frames) - 1
    (report,) = [f for f in result.frames if f.name == bad.name]
    assert report.status != "used" and report.inliers == 0
    assert bad.name in result.outliers["rejected_frames"]


def test_poses_are_those_of_the_truth():
    cam, obs, true_poses = lens_observations("eucm190", seed=4, noise_px=0.0, board=BOARD)
    result = calibrate_observations(obs, "eucm")
    for frame, truth in zip(obs.frames, true_poses):
        est = result.poses[frame.name]
        sign = np.sign(est[0] * truth[0]) or 1.0
        np.testing.assert_allclose(est[:4] * sign, truth[:4], atol=1e-7)
        np.testing.assert_allclose(est[4:], truth[4:], atol=1e-7)
