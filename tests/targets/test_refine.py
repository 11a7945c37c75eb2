"""The refinement pass with the camera model (conica.calib.refine), on
rendered coded boards with exact truth (conica.synth), partial views through
the fisheye presets.

The truth is the renderer's: each corner projected through the true lens at
the true pose; a refined corner more than 3 px from its id's truth is a
wrong id (benchmarks/coded_targets.py counts the same way)."""

from __future__ import annotations

import dataclasses

import numpy as np

from conica.calib.calibrate import calibrate, calibrate_observations
from conica.calib.extract import extract_corners
from conica.calib.refine import refine_with_model
from conica.synth import render_dataset
from conica.tag_boards import AprilGrid, Charuco
from conica.transforms import transform

CHARUCO = Charuco(8, 6, 0.04, 0.03, "4x4_50")
APRILGRID = AprilGrid(6, 6, 0.088, 0.3)


def _rendered(tmp_path, preset, board, frames, seed):
    truth = render_dataset(preset, tmp_path / preset, frames=frames, board=board, seed=seed, partial=True)
    files = [tmp_path / preset / f.image for f in truth.frames]
    obs = extract_corners(files, board, jobs=2, use_cache=False, quiet=True, log=lambda m: None)
    return truth, obs, {str(tmp_path / preset / f.image): f for f in truth.frames}


def _truly_visible(truth, frame):
    """Ids of the ChArUco corners inside the image (3 px from its border)
    and 1 degree inside the image circle, as benchmarks/coded_targets.py
    counts them."""
    uv, (w, h) = frame.corners_px, truth.camera.size
    X = transform(frame.T_cam_board, CHARUCO.points)
    angle = np.degrees(np.arccos(np.clip(X[:, 2] / np.linalg.norm(X, axis=1), -1, 1)))
    ok = np.isfinite(uv).all(axis=1) & (uv[:, 0] > 3) & (uv[:, 0] < w - 4) & (uv[:, 1] > 3) & (uv[:, 1] < h - 4)
    return np.where(ok & (angle < truth.image_circle_deg / 2 - 1))[0]


def test_rim_corners_too_small_for_a_subpixel_window_are_found(tmp_path):
    """Through the 195-degree TUM-VI preset a ChArUco corner near the rim has
    a gap of about a pixel between square and marker: cornerSubPix has no
    window there, but the model's prediction is already within 0.1 px and
    the saddle-point fit places it (measured at seed 3: the pass found 94.7 %
    of 1386 truly visible corners over 40 views, the missed ones with
    windows of 1 px; the saddle fit from the prediction put them within
    0.02-0.09 px of the truth)."""
    truth, obs, by_name = _rendered(tmp_path, "tumvi195", CHARUCO, 16, 3)
    refined = refine_with_model(obs, calibrate_observations(obs, "eucm", log=lambda m: None)).observations
    frames = {f.name: f for f in refined.frames}
    visible = found = wrong = 0
    for name, frame in by_name.items():
        ids = _truly_visible(truth, frame)
        visible += ids.size
        if name in frames:
            f = frames[name]
            found += int(np.isin(ids, f.ids).sum())
            wrong += int((np.linalg.norm(f.corners_px - frame.corners_px[f.ids], axis=1) >= 3).sum())
    assert found >= 0.98 * visible, (found, visible)
    assert wrong == 0


def test_a_corner_far_from_the_prediction_is_not_taken(tmp_path):
    """The refinement takes a corner only near where the model predicts it:
    with the first calibration's centre moved by 3 px, every prediction lies
    3 px from its corner (the first solve's residuals are 0.03 px), and the
    fits that walk there are refused, so the pass adds nothing. (Measured on
    fisheye185 AprilGrid views, seed 3: the three wrong ids of 5528 that the
    pass added lay 3.7-7.9 px from their true pixels, where the saddle fit
    had walked from a prediction 0.03-0.05 px from the truth to an edge of
    the image circle.)"""
    truth, obs, by_name = _rendered(tmp_path, "fisheye185", APRILGRID, 8, 1)
    first = calibrate_observations(obs, "eucm", log=lambda m: None)
    params = first.camera.params.copy()
    params[2] += 3.0
    moved = dataclasses.replace(first, camera=type(first.camera).from_params(params, size=first.camera.size))
    refinement = refine_with_model(obs, moved)
    assert refinement.added == 0
    kept = refine_with_model(obs, first)
    assert kept.added > 20  # the same frames with the true prediction do gain corners


def test_coded_targets_get_the_pass_by_default(tmp_path):
    """``calibrate`` runs the refinement pass for an AprilGrid unless told not
    to (``refine=False``, the command's ``--no-refine``), and the pass adds
    corners on these partial fisheye views."""
    truth, obs, _ = _rendered(tmp_path, "fisheye185", APRILGRID, 8, 1)
    files = [tmp_path / "fisheye185" / f.image for f in truth.frames]
    common = dict(use_cache=False, quiet=True, cross_validate=None, log=lambda m: None)
    first, second = calibrate(files, APRILGRID, **common).passes
    assert first["corners"] == obs.num_corners and second["added"] > 20, (first, second)
    assert calibrate(files, APRILGRID, refine=False, **common).passes == []
