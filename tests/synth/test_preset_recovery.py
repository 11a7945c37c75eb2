"""Each lens preset calibrates back to its truth from true corners (issue 4):
with no noise to 1e-6 px, and with known noise with every parameter error
consistent with the reported standard deviation.

The corners are the presets' own poses (conica.synth.sample_poses) with the
board projected through the true camera, so the detector plays no part."""

from __future__ import annotations

import numpy as np
import pytest

from conica.calib.calibrate import calibrate_observations
from conica.calib.observations import Frame, Observations
from conica.synth import DEFAULT_BOARD, PRESETS, preset, sample_poses
from conica.transforms import transform

FRAMES = 30
EXACT_PX = 1e-6  # the solver stops at relative steps of 1e-10, far below this
NOISE_PX = 0.3
MAX_SIGMAS = 4.0  # issue 4: "a test fails above 4"


def true_corners(lens, noise_px: float, seed: int):
    cam = lens.camera
    rng = np.random.default_rng(seed)
    poses = sample_poses(cam, DEFAULT_BOARD, FRAMES, rng=seed, max_angle=lens.half_fov)
    frames = []
    for i, T in enumerate(poses):
        X = transform(T, DEFAULT_BOARD.points)
        uv, valid = cam.project(X)
        assert valid.all()
        frames.append(Frame(f"frame_{i:03d}", DEFAULT_BOARD.ids, uv + rng.normal(0, noise_px, uv.shape)))
    return Observations(cam.size, DEFAULT_BOARD, frames)


def rays_seen(lens, obs):
    _, _, uv = obs.flat()
    return lens.camera.unproject(uv)[0]


@pytest.mark.parametrize("name", list(PRESETS))
def test_exact_corners_give_the_true_lens(name):
    lens = preset(name)
    obs = true_corners(lens, 0.0, seed=5)
    result = calibrate_observations(obs, lens.camera.model)  # the default fixed set (pinhole: k4 k5 k6)
    rays = rays_seen(lens, obs)
    diff = np.abs(result.camera.project(rays)[0] - lens.camera.project(rays)[0]).max()
    assert diff < EXACT_PX, f"{name}: {diff:.2e} px"


@pytest.mark.parametrize("name", list(PRESETS))
def test_noisy_corners_give_errors_within_the_reported_stddev(name):
    lens = preset(name)
    obs = true_corners(lens, NOISE_PX, seed=6)
    result = calibrate_observations(obs, lens.camera.model)  # the default fixed set (pinhole: k4 k5 k6)
    truth = dict(zip(lens.camera.param_names, lens.camera.params))
    z = {n: (v - truth[n]) / result.stddev[n] for n, v in result.camera.params_dict().items()
         if result.stddev.get(n, 0) > 0}
    assert z and max(abs(v) for v in z.values()) < MAX_SIGMAS, {k: round(v, 2) for k, v in z.items()}
