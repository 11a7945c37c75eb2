"""The same data give the same camera file, bit for bit, apart from the date
and time of the run (issue 10, item 12): the solver runs on one thread, so
the order of Ceres' sums does not vary. UCM-D is the sensitive case: its
focal length and xi are strongly correlated, so with two solver threads the
last bits (2e-6 relative on a real set) changed from run to run."""

from __future__ import annotations

import numpy as np
from calib_synthetic import make_observations

import conica
from conica import Checkerboard
from conica.calib.calibrate import calibrate

BOARD = Checkerboard(9, 6, 0.04)
TIMES = ("date:", "run:", "solve_s:")


def _without_times(path) -> list:
    return [line for line in path.read_text().splitlines() if not line.strip().startswith(TIMES)]


def test_two_runs_write_the_same_camera_file(tmp_path):
    cam = conica.UCMD(fu=720, fv=722, u0=512, v0=384, xi=0.95, k1=-0.12, k2=0.03, k3=0.0, k4=4e-4, k5=-3e-4,
                      size=(1024, 768))
    obs, _ = make_observations(cam, BOARD, np.linspace(0, 45, 16), seed=8, noise_px=0.3, distance=0.5)
    first, second = tmp_path / "a", tmp_path / "b"
    calibrate(obs, model="ucmd", out=first)
    calibrate(obs, model="ucmd", out=second)
    assert _without_times(first / "camera.yaml") == _without_times(second / "camera.yaml")
    assert (first / "residuals.csv").read_bytes() == (second / "residuals.csv").read_bytes()
