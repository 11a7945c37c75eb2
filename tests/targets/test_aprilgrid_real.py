"""AprilGrid detection on real frames (../shared/data/tumvi_euroc_aprilgrid_frames):
Kalibr's 6 x 6 grid (tag 0.088 m, spacing 0.3) through the TUM-VI fisheye.

The check of ids and corner order is independent of our solver's output:
the EUCM calibrated from the six 1024 x 1024 frames is compared with
Basalt's published EUCM of the same camera (reference_basalt/, at 512 x
512, so focal lengths and centre doubled, the centre as (c + 0.5) 2 - 0.5
for pixel centres at integers); a wrong id or corner order would pull it
far away or be rejected as outliers."""

from __future__ import annotations

import json

import numpy as np
import pytest

from conica.calib.calibrate import calibrate, calibrate_observations
from conica.calib.extract import extract_corners
from conica.tag_boards import AprilGrid

GRID = AprilGrid(6, 6, 0.088, 0.3)


@pytest.fixture
def frames_dir(data_dir):
    path = data_dir / "tumvi_euroc_aprilgrid_frames"
    if not path.is_dir():
        pytest.skip(f"AprilGrid frames not found at {path}")
    return path


def test_tumvi_1024_tags_corners_and_eucm_against_basalt(frames_dir, tmp_path):
    files = sorted((frames_dir / "tumvi_1024").glob("*.png"))
    obs = extract_corners(files, GRID, jobs=2, use_cache=False, quiet=True, log=lambda m: None)
    per_frame = {f.name.rsplit("/", 1)[-1]: f.ids.size for f in obs.frames}
    assert len(per_frame) == 6, per_frame
    # The frames facing the board show all 36 tags (144 corners).
    assert per_frame["1520525725372653511.png"] >= 120 and per_frame["r45.png"] >= 120, per_frame
    assert obs.num_corners >= 600, per_frame
    result = calibrate_observations(obs, "eucm", log=lambda m: None)
    ref = json.loads((frames_dir / "reference_basalt" / "tumvi_512_eucm_calib.json").read_text())
    intr = ref["value0"]["intrinsics"][0]["intrinsics"]
    expected = np.array([2 * intr["fx"], 2 * intr["fy"], (intr["cx"] + 0.5) * 2 - 0.5, (intr["cy"] + 0.5) * 2 - 0.5,
                         intr["alpha"], intr["beta"]])
    got = result.camera.params
    np.testing.assert_allclose(got[:2], expected[:2], rtol=0.005)  # focal lengths to 0.5 %
    np.testing.assert_allclose(got[2:4], expected[2:4], atol=6.0)  # principal point to 6 px of 1024
    np.testing.assert_allclose(got[4:], expected[4:], atol=0.01)
    assert result.rms_px < 0.2 and result.outliers["corners"] <= 0.01 * obs.num_corners


def test_tumvi_1024_refinement_with_the_model_finds_the_rim_corners(frames_dir):
    """The first pass decodes 168 of the 216 tags; the refinement pass predicts
    the rest through the first calibration and finds them in the image
    (measured: 670 corners, then 864, every corner of every tag of the six
    frames; ccrs 0.11.1 finds 864 too). The median reprojection error is below
    ccrs 0.11.1's on the same frames, 0.064 px (its report.txt, "median
    reprojection error: 0.06429 px"; measured 0.058 px with the saddle-point
    fit of conica.calib.saddle, 0.078 px with cornerSubPix alone)."""
    files = sorted((frames_dir / "tumvi_1024").glob("*.png"))
    result = calibrate(files, GRID, refine=True, use_cache=False, quiet=True, log=lambda m: None)
    first, second = result.passes
    assert second["corners"] > first["corners"] + 100 and second["corners"] >= 850, result.passes
    assert result.outliers["corners"] <= 0.01 * second["corners"] and result.rms_px < 0.15
    residual = np.array([np.hypot(r[4], r[5]) for r in result.residuals if r[6] == "inlier"])
    assert residual.size >= 850 and np.median(residual) < 0.064, np.median(residual)
    ref = json.loads((frames_dir / "reference_basalt" / "tumvi_512_eucm_calib.json").read_text())
    intr = ref["value0"]["intrinsics"][0]["intrinsics"]
    np.testing.assert_allclose(result.camera.params[:2], [2 * intr["fx"], 2 * intr["fy"]], rtol=0.005)
    np.testing.assert_allclose(result.camera.params[4:], [intr["alpha"], intr["beta"]], atol=0.002)
