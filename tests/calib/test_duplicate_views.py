"""The same view given more than once is one view (conica.calib.calibrate).

Copies of an image, the same corner file named twice, or frames of an
Observations that repeat another frame's ids and corners exactly add no
information: counting them as independent views would pass the 3-frame
minimum with one view and shrink every standard deviation by the square
root of the number of copies. The first is kept; the others are named in a
warning and in Observations.skipped."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from calib_render import small_board_image
from calib_synthetic import lens_observations

from conica import Checkerboard
from conica.calib.calibrate import calibrate, load_observations
from conica.calib.corners_io import write_corners_json
from conica.calib.observations import Frame, Observations
from conica.errors import CalibrationError

BOARD = Checkerboard(9, 6, 0.04)


@pytest.fixture(scope="module")
def views():
    _, obs, _ = lens_observations("eucm120", seed=31, noise_px=0.3, board=BOARD, views=10)
    return obs


def test_ten_copies_of_one_image_are_one_view(tmp_path):
    board = Checkerboard(9, 6, 0.03)
    image = small_board_image(board, 12.0)[1]
    names = [tmp_path / f"copy{k}.png" for k in range(10)]
    for name in names:
        cv2.imwrite(str(name), image)
    messages = []
    obs = load_observations(names, board, quiet=True, use_cache=False, log=messages.append)
    assert [f.name for f in obs.frames] == [str(names[0])]
    assert set(obs.skipped) == {str(n) for n in names[1:]}
    assert all(str(names[0]) in why for why in obs.skipped.values())
    (warning,) = [m for m in messages if "copy1.png" in m]
    assert all(str(n) in warning for n in names)
    with pytest.raises(CalibrationError, match="only 1 of 1 frames"):
        calibrate(names, board, quiet=True, log=lambda m: None)


def test_the_same_corner_file_twice_changes_nothing(views, tmp_path):
    path = tmp_path / "corners.json"
    write_corners_json(views, path)
    once = calibrate([path])
    messages = []
    twice = calibrate([path, path], log=messages.append)
    # The second copy carries no information: the same estimate and the same
    # standard deviations (today's code divided them by sqrt(2)).
    np.testing.assert_allclose(twice.camera.params, once.camera.params, rtol=1e-12)
    for name, sd in once.stddev.items():
        assert twice.stddev[name] == pytest.approx(sd, rel=1e-9), name
    assert twice.frames_total == once.frames_total == len(views.frames)
    assert len(twice.skipped) == len(views.frames)
    assert any("view" in m and "counted once" in m for m in messages)


def test_repeated_frames_of_observations_are_dropped_and_named(views):
    copies = {"againA": 2, "againB": 5}  # name -> the frame it repeats
    frames = list(views.frames) + [Frame(name, views.frames[j].ids.copy(), views.frames[j].corners_px.copy())
                                   for name, j in copies.items()]
    obs = Observations(views.image_size, views.board, frames)
    messages = []
    result = calibrate(obs, log=messages.append)
    assert result.frames_total == len(views.frames)
    assert set(result.skipped) == set(copies)
    for name, j in copies.items():
        assert views.frames[j].name in result.skipped[name]
    assert any("againA" in m and "againB" in m for m in messages)


def test_a_frame_that_differs_in_one_corner_is_its_own_view(views):
    again = Frame("again", views.frames[4].ids.copy(), views.frames[4].corners_px.copy())
    again.corners_px[0, 0] += 0.01
    obs = Observations(views.image_size, views.board, list(views.frames) + [again])
    result = calibrate(obs, log=lambda m: None)
    assert result.frames_total == len(views.frames) + 1 and not result.skipped
