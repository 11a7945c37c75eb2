"""Rendered images calibrate back to the true lens (issue 4): detected
corners, the true model family, projection error against the truth over the
covered field of view."""

from __future__ import annotations

import pytest

from conica.accuracy import projection_error
from conica.synth import render_dataset

calibrate_module = pytest.importorskip("conica.calib.calibrate")

# Issue 4: "with detected corners, the projection error against truth is
# reported and stays under 0.2 px".
PROJECTION_TOLERANCE_PX = 0.2
FRAMES = 30


@pytest.mark.parametrize("name", ["pinhole", "tumvi195", "wide120", "fisheye185"])
def test_calibrating_rendered_images_recovers_the_lens(name, board, tmp_path):
    truth = render_dataset(name, tmp_path / name, frames=FRAMES, seed=2)
    images = [tmp_path / name / f.image for f in truth.frames]
    result = calibrate_module.calibrate(images, board, model=truth.camera.model, quiet=True, use_cache=False)
    assert result.frames_used >= FRAMES - 1
    rms, worst = projection_error(truth.camera, result.camera, max_angle=truth.covered_angle())
    assert rms < PROJECTION_TOLERANCE_PX, f"{name}: projection error RMS {rms:.3f} px, max {worst:.3f} px"
