"""AprilGrid and ChArUco boards rendered with exact truth (conica.synth) and
detected again, with partial views (parts of the board outside the image
or the image circle), through the 185-degree fisheye preset.

The truth is the renderer's: each corner projected through the true lens
at the true pose; detected corners are compared with it by id (a corner
more than 3 px from its id's truth is a wrong id). The calibration's
projection error against the true lens is taken over the covered field:
at the true pixels of every detected corner, the ray of the true lens
projected through the calibrated one.

Measured (8 frames each, seed 1, the detector alone, without the
refinement pass; benchmarks/coded_targets.py runs every preset with it),
with the saddle-point fit of conica.calib.saddle: AprilGrid 797 corners,
78.4 % of the truly visible ones (those of tags wholly inside the image and
the image circle) found, none wrong, error mean 0.026 px, p95 0.056 px,
projection error against the true lens 0.011 px RMS; ChArUco 229 corners,
82.1 %, none wrong, mean 0.027 px, p95 0.063 px, projection 0.013 px.
With cornerSubPix alone they were 0.049 / 0.105 px and 0.065 / 0.199 px,
and ChArUco's projection error 0.093 px, which needed a bound of 0.15 px;
both are now held to the issue's 0.05 px."""

from __future__ import annotations

import numpy as np
import pytest

from conica.calib.calibrate import calibrate_observations
from conica.calib.extract import extract_corners
from conica.synth import render_dataset
from conica.tag_boards import AprilGrid, Charuco

BOARDS = {"aprilgrid": AprilGrid(6, 6, 0.088, 0.3), "charuco": Charuco(8, 6, 0.04, 0.03, "4x4_50")}
#: RMS projection error against the true lens, px (module text).
PROJECTION_BOUND = {"aprilgrid": 0.05, "charuco": 0.05}


@pytest.mark.parametrize("name", list(BOARDS))
def test_rendered_coded_board_detects_and_calibrates(tmp_path, name):
    board = BOARDS[name]
    truth = render_dataset("fisheye185", tmp_path / name, frames=8, board=board, seed=1, partial=True)
    files = [tmp_path / name / f.image for f in truth.frames]
    obs = extract_corners(files, board, jobs=2, use_cache=False, quiet=True, log=lambda m: None)
    by_name = {str(tmp_path / name / f.image): f for f in truth.frames}
    errors, wrong = [], 0
    for frame in obs.frames:
        true_uv = by_name[frame.name].corners_px[frame.ids]
        d = np.linalg.norm(frame.corners_px - true_uv, axis=1)
        wrong += int((~(d < 3.0)).sum())
        errors.append(d[d < 3.0])
    errors = np.concatenate(errors)
    assert obs.num_corners >= 150
    assert wrong <= 0.01 * obs.num_corners
    assert errors.mean() <= 0.05 and np.percentile(errors, 95) <= 0.12
    # Some views are partial: not every corner of the board in them.
    assert any(f.ids.size < board.num_points for f in obs.frames)
    result = calibrate_observations(obs, "eucm", log=lambda m: None)
    true_cam = truth.camera
    uv = np.concatenate([by_name[f.name].corners_px[f.ids] for f in obs.frames])
    rays, ok = true_cam.unproject(uv)
    projected, valid = result.camera.project(rays[ok])
    err = np.linalg.norm(projected[valid] - uv[ok][valid], axis=1)
    assert valid.all() and np.sqrt(np.mean(err ** 2)) <= PROJECTION_BOUND[name], (np.sqrt(np.mean(err ** 2)), err.max())
