"""The saddle-point fit of X-junctions (conica.calib.saddle) against junctions
whose positions are known independently of it.

1. Junctions drawn in the test: two straight lines through a chosen point
   at chosen angles, the quadrants' levels averaged over 16 x 16 sub-pixels
   per pixel, blurred and rounded to 8 bits; the golden position is the
   chosen point.
2. Rendered AprilGrids (conica.synth, the renderer's exact truth: each tag
   corner projected through the true lens at the true pose), from starts
   0.5 px away: measured 0.026 px mean error through the pinhole preset
   against cornerSubPix's 0.054 px with its best window (module text of
   conica.calib.saddle).
"""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from conica.calib.refine import _nearest_neighbours
from conica.calib.saddle import corner_clearance, fit_radii, saddle_points
from conica.synth import render_dataset
from conica.tag_boards import AprilGrid

SUB = 16  # sub-pixels per pixel along each axis


def drawn_junction(centre, angles_deg, size=41, dark=40.0, light=200.0, blur=0.8) -> np.ndarray:
    """An X-junction at ``centre`` (pixel centres at integers) between the
    lines at ``angles_deg``, anti-aliased by SUB x SUB sub-pixels and blurred."""
    offsets = (np.arange(SUB) + 0.5) / SUB - 0.5
    v, u = np.mgrid[0:size, 0:size].astype(float)
    fine_u = (u[:, :, None, None] + offsets[None, None, None, :]) - centre[0]
    fine_v = (v[:, :, None, None] + offsets[None, None, :, None]) - centre[1]
    sides = [np.sign(-np.sin(np.radians(a)) * fine_u + np.cos(np.radians(a)) * fine_v) for a in angles_deg]
    level = np.where(sides[0] * sides[1] > 0, dark, light).mean(axis=(2, 3))
    return np.clip(np.round(cv2.GaussianBlur(level, (0, 0), blur)), 0, 255).astype(np.uint8)


@pytest.mark.parametrize("centre, angles", [((20.37, 19.81), (0.0, 90.0)), ((19.62, 20.28), (17.0, 121.0)),
                                            ((20.05, 20.49), (-35.0, 30.0))])
def test_drawn_junction_found_to_a_fortieth_of_a_pixel(centre, angles):
    """Measured: at most 0.015 px off at radius 3, 0.010 px at radius 5 and 8
    (the pixels of a blurred edge, rounded to 8 bits, are not exactly
    point-symmetric about a junction between pixel centres; bicubic
    interpolation between them gave the same; it matters most for edges along
    the pixel axes)."""
    image = drawn_junction(np.array(centre), angles)
    starts = np.array(centre) + np.array([[0.6, -0.4], [-0.5, -0.5], [0.3, 0.55]])
    for radius in (3, 5, 8):
        found_at, ok = saddle_points(image, starts, np.full(len(starts), radius))
        assert ok.all()
        np.testing.assert_allclose(found_at, np.tile(centre, (len(starts), 1)), atol=0.025)


def test_no_junction_no_saddle():
    v, u = np.mgrid[0:41, 0:41].astype(float)
    edge = cv2.GaussianBlur(np.where(u + 0.3 * v < 26.0, 40.0, 200.0), (0, 0), 0.8).astype(np.uint8)
    flat = np.full((41, 41), 128, np.uint8)
    for image in (edge, flat):
        assert not saddle_points(image, np.array([[20.0, 20.0]]), np.array([5]))[1].any()


def test_junction_at_the_border_not_found():
    image = drawn_junction(np.array([2.3, 20.1]), (0.0, 90.0))
    assert not saddle_points(image, np.array([[2.3, 20.1]]), np.array([5]))[1].any()


def test_rendered_aprilgrid_corners_closer_to_the_truth_than_cornersubpix(tmp_path):
    grid = AprilGrid(6, 6, 0.088, 0.3)
    truth = render_dataset("pinhole", tmp_path / "grid", frames=4, board=grid, seed=3, partial=True)
    neighbour = _nearest_neighbours(grid.points)
    spacing_m = np.linalg.norm(grid.points - grid.points[neighbour], axis=1)
    rng = np.random.default_rng(0)
    saddle_err, subpix_err = [], []
    for frame in truth.frames:
        gray = cv2.imread(str(tmp_path / "grid" / frame.image), cv2.IMREAD_GRAYSCALE)
        uv = frame.corners_px
        w, h = truth.camera.size
        inside = np.isfinite(uv).all(axis=1) & np.isfinite(uv[neighbour]).all(axis=1)
        inside &= (uv[:, 0] > 15) & (uv[:, 0] < w - 16) & (uv[:, 1] > 15) & (uv[:, 1] < h - 16)
        ids = np.where(inside)[0]
        clearance_px = corner_clearance(grid) * np.linalg.norm(uv[ids] - uv[neighbour[ids]], axis=1) / spacing_m[ids]
        start = uv[ids] + rng.uniform(-0.5, 0.5, (ids.size, 2))
        found_at, ok = saddle_points(gray, start, fit_radii(clearance_px))
        assert ok.mean() > 0.98, ok.mean()
        saddle_err.append(np.linalg.norm(found_at[ok] - uv[ids][ok], axis=1))
        half = int(np.median(np.round(0.6 * clearance_px)))  # cornerSubPix's best window on these (module text)
        subpix = cv2.cornerSubPix(gray, start.astype(np.float32).reshape(-1, 1, 2), (half, half), (-1, -1),
                                  (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-3)).reshape(-1, 2)
        subpix_err.append(np.linalg.norm(subpix - uv[ids], axis=1))
    saddle_err, subpix_err = np.concatenate(saddle_err), np.concatenate(subpix_err)
    assert saddle_err.size > 300
    assert saddle_err.mean() < 0.04 and np.percentile(saddle_err, 95) < 0.09, saddle_err.mean()
    assert saddle_err.mean() < 0.7 * subpix_err[subpix_err < 1].mean(), (saddle_err.mean(), subpix_err.mean())
