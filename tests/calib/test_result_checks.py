"""A calibration is checked before it is returned or written
(conica.calib.sanity): corners outside the image are an input error; a
result no camera could have is a CalibrationError and nothing is written;
a result that may be right but is suspect carries warnings, logged and
recorded in camera.yaml.

The thresholds are the documented ones (docs/calibration.md, section 5),
written out here rather than imported, so that a changed constant fails."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from calib_synthetic import lens_observations, make_observations

import conica
from conica import Checkerboard
from conica.calib.calibrate import calibrate, calibrate_observations
from conica.calib.corners_io import write_corners_json
from conica.calib.observations import Frame, Observations
from conica.calib.sanity import result_warnings
from conica.camera_file import load_with_extra
from conica.cli import main
from conica.errors import CalibrationError, InputError

BOARD = Checkerboard(9, 6, 0.04)


def quiet(message: str) -> None:
    pass


@pytest.fixture(scope="module")
def exact():
    """An exact calibration of the 120° EUCM (1024 x 768): every check passes."""
    cam, obs, _ = lens_observations("eucm120", seed=41, noise_px=0.0, board=BOARD, views=10)
    return obs, calibrate_observations(obs, "eucm", log=quiet)


def with_params(result, **values):
    """``result`` with some camera parameters replaced."""
    p = result.camera.params_dict()
    p.update(values)
    return dataclasses.replace(result, camera=type(result.camera)(size=result.camera.size, **p))


# --- corners outside the image ------------------------------------------------------------------------

def test_corners_scaled_by_a_million_are_an_input_error_naming_frame_and_corner(exact, tmp_path, capsys):
    obs, _ = exact
    scaled = Observations(obs.image_size, obs.board, [Frame(f.name, f.ids, f.corners_px * 1e6) for f in obs.frames])
    write_corners_json(scaled, tmp_path / "c.json")
    out = tmp_path / "out"
    assert main(["calibrate", str(tmp_path / "c.json"), "--out", str(out)]) != 0
    err = capsys.readouterr().err
    first = scaled.frames[0]
    assert first.name in err and f"corner {first.ids[0]}" in err and "1024x768" in err
    assert not out.exists()


@pytest.mark.parametrize("where, inside", [
    ((-0.49, 100.0), True), ((-0.51, 100.0), False),
    ((1023.49, 100.0), True), ((1023.51, 100.0), False),
    ((100.0, 767.49), True), ((100.0, 767.51), False),
])
def test_half_a_pixel_beyond_the_pixel_centres_is_the_image_edge(exact, where, inside):
    obs, _ = exact
    frames = list(obs.frames)
    moved = Frame(frames[3].name, frames[3].ids, frames[3].corners_px.copy())
    moved.corners_px[5] = where
    frames[3] = moved
    changed = Observations(obs.image_size, obs.board, frames)
    if inside:
        calibrate_observations(changed, "eucm", log=quiet)
    else:
        with pytest.raises(InputError, match=f"{moved.name}: corner {moved.ids[5]} at"):
            calibrate(changed, log=quiet)


# --- results no camera could have: errors -------------------------------------------------------------

def test_a_plausible_result_has_no_warnings(exact):
    _, result = exact
    assert result.warnings == [] and result_warnings(result) == []


@pytest.mark.parametrize("u0, v0, ok", [(-0.4, 380.0, True), (-0.6, 380.0, False), (1023.6, 380.0, False),
                                        (500.0, -0.6, False), (500.0, 767.4, True), (500.0, 767.6, False)])
def test_a_principal_point_outside_the_image_is_an_error(exact, u0, v0, ok):
    result = with_params(exact[1], u0=u0, v0=v0)
    if ok:
        result_warnings(result)
    else:
        with pytest.raises(CalibrationError, match="principal point"):
            result_warnings(result)


@pytest.mark.parametrize("name", ["fu", "fv"])
@pytest.mark.parametrize("times_width, ok", [(0.011, True), (0.009, False), (99.0, True), (101.0, False)])
def test_a_focal_length_beyond_a_hundredth_or_a_hundred_image_widths_is_an_error(exact, name, times_width, ok):
    result = with_params(exact[1], **{name: times_width * 1024})
    if ok:
        result_warnings(result)
    else:
        with pytest.raises(CalibrationError, match="focal length"):
            result_warnings(result)


def test_an_rms_above_five_percent_of_the_diagonal_is_an_error_and_nothing_is_written(tmp_path):
    # 40 px of noise per axis on a 640 x 480 image: the residual norm's RMS
    # is about 40 sqrt(2) = 57 px, above 5 % of the 800 px diagonal (40 px).
    # Frames whose noisy corners left the image are dropped (an input error).
    cam, obs, _ = lens_observations("pinhole", seed=3, noise_px=40.0, board=BOARD, views=20)
    inside = [f for f in obs.frames if (f.corners_px >= 0).all() and (f.corners_px <= [639, 479]).all()]
    out = tmp_path / "out"
    with pytest.raises(CalibrationError, match="5 % of the image diagonal"):
        calibrate(Observations(obs.image_size, obs.board, inside), out=out, log=quiet)
    assert not out.exists()
    ok = dataclasses.replace(_exact_pinhole(), rms_px=0.049 * 800)
    assert not any("diagonal" in w for w in result_warnings(ok))


def _exact_pinhole():
    cam, obs, _ = lens_observations("pinhole", seed=3, noise_px=0.0, board=BOARD, views=10)
    return calibrate_observations(obs, "pinhole", log=quiet)


# --- results that may be right: warnings --------------------------------------------------------------

def test_an_rms_above_a_pixel_is_a_warning_logged_and_written(tmp_path):
    # 1 px of noise per axis: an RMS norm of about sqrt(2) px.
    _, obs, _ = lens_observations("eucm120", seed=42, noise_px=1.0, board=BOARD, views=10)
    messages = []
    result = calibrate(obs, out=tmp_path / "out", log=messages.append)
    (warning,) = result.warnings
    assert "above 1 px" in warning and warning in messages
    _, extra = load_with_extra(tmp_path / "out" / "camera.yaml")
    assert extra["calibration"]["warnings"] == [warning]


def test_a_parameter_on_its_bound_is_a_warning():
    # A pincushion pinhole lens (k1 > 0) bends rays the other way from a
    # mirror: UCM's xi wants to be negative and stops at its lower bound 0.
    lens = conica.Pinhole(fu=800.0, fv=801.0, u0=322.0, v0=241.0, k1=0.15, k2=0, p1=0, p2=0, k3=0, k4=0, k5=0, k6=0,
                          size=(640, 480))
    obs, _ = make_observations(lens, BOARD, np.linspace(0, 15, 20), seed=5, noise_px=0.2, distance=1.0)
    assert conica.UCM.lower_bounds[4] == 0.0
    result = calibrate_observations(obs, "ucm", log=quiet)
    assert any("xi" in w and "lower bound 0" in w for w in result.warnings), result.warnings
    # A fixed parameter at its bound is the caller's choice, not a finding.
    fixed = with_params(result, xi=0.0)
    fixed = dataclasses.replace(fixed, fixed=("xi",))
    assert not any("xi" in w for w in result_warnings(fixed))


def test_fewer_than_half_of_the_frames_used_is_a_warning(exact):
    obs, _ = exact
    n = len(obs.frames)
    blank = [f"blank{k}.png" for k in range(n + 1)]  # more images without a board than with one
    result = calibrate_observations(Observations(obs.image_size, obs.board, list(obs.frames), no_board=blank),
                                    "eucm", log=quiet)
    assert result.frames_used == n and result.frames_total == 2 * n + 1
    assert any(f"{n} of {2 * n + 1} frames" in w for w in result.warnings), result.warnings
    half = calibrate_observations(Observations(obs.image_size, obs.board, list(obs.frames), no_board=blank[:n]),
                                  "eucm", log=quiet)
    assert half.warnings == []
