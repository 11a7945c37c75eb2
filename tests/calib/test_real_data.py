"""Calibrations of the real image sets in ../shared/data (skipped where absent).

Reference values come from outside conica: OpenCV's published fisheye
calibration of opencv_fisheye_stereo_jy (data README), cv2.fisheye.calibrate
and the OpenCV sample's left_intrinsics.yml. Detections are cached for the
session (conftest), and each set is detected once per module."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from calib_data import shared_data

from conica import Checkerboard
from conica.calib.calibrate import calibrate, calibrate_observations, load_observations
from conica.report.assess import assess

pytestmark = pytest.mark.slow

DATA = shared_data()
#: OpenCV fisheye (KB4) on the left camera of the JY stereo set (data README).
OPENCV_JY_LEFT = {"fu": 558.478, "fv": 560.507, "u0": 620.459, "v0": 381.939}
FOCAL_REL_TOL = 0.01  # the acceptance: 1 % in focal length
CENTRE_TOL_PX = 3.0  # and 3 px in the principal point
#: A usable fisheye calibration from checkerboard corners: the paper's Table
#: I reports 0.14-0.33 px per axis, i.e. an RMS norm of 0.2-0.47 px.
MAX_FISHEYE_RMS_PX = 0.5


def observations(folder: str, cols: int, rows: int, square: float, pattern: str = "*"):
    if DATA is None:
        pytest.skip("shared data not found")
    files = sorted((DATA / folder).glob(pattern))
    return load_observations(files, Checkerboard(cols, rows, square), quiet=True, log=lambda m: None)


@pytest.fixture(scope="module")
def jy():
    obs = observations("opencv_fisheye_stereo_jy/left", 8, 6, 0.0244, "*.jpg")
    return obs, calibrate_observations(obs, "kb4")


def test_jy_left_kb4_agrees_with_opencv_published_values(jy):
    _, result = jy
    p = result.camera.params_dict()
    for name in ("fu", "fv"):
        assert abs(p[name] / OPENCV_JY_LEFT[name] - 1) < FOCAL_REL_TOL, name
    for name in ("u0", "v0"):
        assert abs(p[name] - OPENCV_JY_LEFT[name]) < CENTRE_TOL_PX, name


def test_jy_left_kb4_rms_no_worse_than_cv2_fisheye_on_the_same_corners(jy):
    obs, result = jy
    used = {}
    for name, pid, u, v, _du, _dv, status in result.residuals:
        if status == "inlier":
            used.setdefault(name, []).append((pid, u, v))
    frames = [np.array(used[f.name]) for f in obs.frames if f.name in used]
    object_points = [obs.board.points[c[:, 0].astype(int)].reshape(-1, 1, 3) for c in frames]
    image_points = [c[:, 1:].reshape(-1, 1, 2) for c in frames]
    flags = cv2.fisheye.CALIB_RECOMPUTE_EXTRINSIC | cv2.fisheye.CALIB_FIX_SKEW
    criteria = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 200, 1e-12)
    cv_rms = cv2.fisheye.calibrate(object_points, image_points, obs.image_size, None, None, flags=flags,
                                   criteria=criteria)[0]
    # Both minimise the same squared error of the same model on the same
    # corners; ours may not lose by more than rounding.
    assert result.rms_px <= cv_rms * (1 + 1e-4), (result.rms_px, cv_rms)


def test_jy_left_eucm_within_ten_percent_of_kb4(jy):
    obs, kb4 = jy
    eucm = calibrate_observations(obs, "eucm")
    assert eucm.rms_px <= 1.10 * kb4.rms_px


def test_jy_left_by_default_eucm_is_called_a_lower_bound_and_ucmd_is_not(jy):
    """The contiguous halves of jy left differ by about 4 times their combined
    uncertainty with EUCM, by less than it with UCM-D (docs/results.md,
    "Cross-validation on real data"; mrcal's OPENCV8 likewise on the same
    corners, issue 14). The residuals alone do not tell (EUCM's are 1.3
    times the neighbour noise, below NOISE_RATIO): the default calibration's
    automatic halves must, and must not flag UCM-D."""
    obs, _ = jy
    eucm = calibrate(obs, model="eucm", log=lambda m: None)
    assert eucm.cross_validation["models"][0]["pairs"][0]["covered"]["ratio"] > 2.0
    a = assess(eucm)
    assert a.verdict != "good" and any("lower bound dominated by model error" in r for r in a.reasons)
    ucmd = calibrate(obs, model="ucmd", log=lambda m: None)
    assert ucmd.cross_validation["models"][0]["pairs"][0]["covered"]["ratio"] < 1.0
    assert assess(ucmd).misfit is None


@pytest.mark.parametrize("folder, cols, rows, square", [
    ("ocamcalib/urban_fisheye1", 6, 8, 0.0325),
    ("ocamcalib/scaramuzza_fisheye190deg", 6, 7, 0.030),
    ("ocamcalib/mei_parabolic_omni", 6, 8, 0.041),
])
def test_wide_sets_calibrate_with_eucm_untuned(folder, cols, rows, square):
    obs = observations(folder, cols, rows, square, "*.jpg")
    result = calibrate_observations(obs, "eucm")
    w, h = obs.image_size
    assert result.rms_px < MAX_FISHEYE_RMS_PX
    assert result.frames_used == len(obs.frames)
    # Fisheye and mirror lenses land in EUCM's elliptic or parabolic range (paper Table I: alpha 0.57-0.63).
    assert 0.5 < result.camera.params_dict()["alpha"] < 1.0
    assert abs(result.camera.params[2] - (w - 1) / 2) < 0.1 * w and abs(result.camera.params[3] - (h - 1) / 2) < 0.1 * h


def test_pinhole_sample_agrees_with_left_intrinsics_yml():
    obs = observations("opencv_samples_stereo_pinhole", 9, 6, 0.025, "left*.jpg")
    ref = cv2.FileStorage(str(DATA / "opencv_samples_stereo_pinhole" / "left_intrinsics.yml"), cv2.FILE_STORAGE_READ)
    K = ref.getNode("camera_matrix").mat()
    result = calibrate_observations(obs, "pinhole")
    p = result.camera.params_dict()
    assert abs(p["fu"] / K[0, 0] - 1) < FOCAL_REL_TOL and abs(p["fv"] / K[1, 1] - 1) < FOCAL_REL_TOL
    assert abs(p["u0"] - K[0, 2]) < CENTRE_TOL_PX and abs(p["v0"] - K[1, 2]) < CENTRE_TOL_PX
    # OpenCV's sample reports an average error of 0.39 px; ours on the same images is no worse.
    assert result.rms_px < ref.getNode("avg_reprojection_error").real()


def test_babelcalib_corner_files_calibrate_with_eucm():
    if DATA is None:
        pytest.skip("shared data not found")
    folder = DATA / "babelcalib_ov_plane" / "data" / "ov_plane" / "corners" / "train"
    obs = load_observations(sorted(folder.glob("*.orpc")))
    result = calibrate_observations(obs, "eucm")
    assert result.frames_used == 18 and result.rms_px < MAX_FISHEYE_RMS_PX
