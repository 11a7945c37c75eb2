"""render_dataset and truth.json: content against independent projections,
round trip, determinism, and never a partial or clobbered folder."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

import conica
from conica.errors import OutputExistsError
from conica.synth import Lens, TruthFileError, load_truth, preset, render_dataset
from conica.transforms import pose_rotation, transform

FRAMES = 3
# corners_px against OpenCV's projectPoints / eq. 11 by hand: both evaluate
# the same formula in double precision, so they agree to rounding.
PROJECTION_TOLERANCE_PX = 1e-9


@pytest.fixture(scope="module")
def pinhole_dataset(tmp_path_factory):
    out = tmp_path_factory.mktemp("synth") / "pinhole"
    truth = render_dataset("pinhole", out, frames=FRAMES, seed=5)
    return out, truth


def test_the_folder_holds_the_images_and_the_truth(pinhole_dataset):
    out, truth = pinhole_dataset
    assert sorted(p.name for p in out.iterdir()) == ["img_000.png", "img_001.png", "img_002.png", "truth.json"]
    for frame in truth.frames:
        image = cv2.imread(str(out / frame.image), cv2.IMREAD_UNCHANGED)
        assert image.dtype == np.uint8 and image.shape == (480, 640)


def test_truth_json_has_the_documented_fields(pinhole_dataset, board):
    out, _ = pinhole_dataset
    doc = json.loads((out / "truth.json").read_text())
    assert doc["model"] == "pinhole" and doc["image_size"] == [640, 480]
    assert doc["params"] == preset("pinhole").camera.params_dict()
    assert doc["board"] == {"type": "checkerboard", "cols": 9, "rows": 6, "square": 0.03}
    assert len(doc["frames"]) == FRAMES
    for frame in doc["frames"]:
        assert set(frame) == {"image", "T_cam_board", "corners_px"}
        T = np.array(frame["T_cam_board"])
        assert T.shape == (7,) and np.isclose(np.linalg.norm(T[:4]), 1.0, atol=1e-12)
        assert np.array(frame["corners_px"]).shape == (board.num_points, 2)


def test_corners_px_are_opencvs_projection_in_board_id_order(pinhole_dataset, board):
    _, truth = pinhole_dataset
    p = truth.camera.params_dict()
    K = np.array([[p["fu"], 0, p["u0"]], [0, p["fv"], p["v0"]], [0, 0, 1]])
    dist = np.array([p[n] for n in ("k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6")])
    for frame in truth.frames:
        rvec, _ = cv2.Rodrigues(pose_rotation(frame.T_cam_board))
        expected, _ = cv2.projectPoints(board.points, rvec, frame.T_cam_board[4:], K, dist)
        assert np.abs(frame.corners_px - expected.reshape(-1, 2)).max() < PROJECTION_TOLERANCE_PX


def test_fisheye_corners_px_follow_eq_11(small_fisheye, board, tmp_path):
    truth = render_dataset(small_fisheye, tmp_path / "fe", frames=2, seed=1, supersample=1)
    p = truth.camera.params_dict()
    for frame in truth.frames:
        X = transform(frame.T_cam_board, board.points)
        eta = p["alpha"] * np.sqrt(p["beta"] * (X[:, 0] ** 2 + X[:, 1] ** 2) + X[:, 2] ** 2) \
            + (1 - p["alpha"]) * X[:, 2]
        expected = np.stack([p["fu"] * X[:, 0] / eta + p["u0"], p["fv"] * X[:, 1] / eta + p["v0"]], axis=1)
        assert np.abs(frame.corners_px - expected).max() < PROJECTION_TOLERANCE_PX
    assert truth.image_circle_deg == pytest.approx(185.0)


def test_a_camera_file_may_be_given_as_a_path(small_fisheye, tmp_path):
    # The docstring's "a YAML camera file" as the pathlib.Path a Python caller holds;
    # a Path was once taken for a Lens (AttributeError: no attribute 'camera').
    lens_file = tmp_path / "lens.yaml"
    conica.save(small_fisheye.camera, lens_file)
    truth = render_dataset(lens_file, tmp_path / "fe", frames=1, seed=1, supersample=1)
    np.testing.assert_array_equal(truth.camera.params, small_fisheye.camera.params)


def test_truth_round_trips(pinhole_dataset):
    out, truth = pinhole_dataset
    again = load_truth(out / "truth.json")
    assert again.camera == truth.camera and again.board == truth.board
    assert [f.image for f in again.frames] == [f.image for f in truth.frames]
    for a, b in zip(again.frames, truth.frames):
        assert np.array_equal(a.T_cam_board, b.T_cam_board)  # floats written in full precision
        assert np.array_equal(a.corners_px, b.corners_px)
    assert again.seed == 5 and again.lens == "pinhole"


def test_the_same_seed_gives_the_same_dataset(pinhole_dataset, tmp_path):
    out, _ = pinhole_dataset
    render_dataset("pinhole", tmp_path / "again", frames=FRAMES, seed=5)
    for name in ["img_000.png", "img_002.png", "truth.json"]:
        assert (tmp_path / "again" / name).read_bytes() == (out / name).read_bytes()


def test_a_non_empty_folder_is_refused_and_kept(tmp_path):
    out = tmp_path / "busy"
    out.mkdir()
    (out / "mine.txt").write_text("precious")
    with pytest.raises(OutputExistsError, match="not empty"):
        render_dataset("pinhole", out, frames=1)
    assert [p.name for p in out.iterdir()] == ["mine.txt"]


def test_force_replaces_a_folder_whole(tmp_path):
    out = tmp_path / "busy"
    out.mkdir()
    (out / "old.txt").write_text("old")
    render_dataset("pinhole", out, frames=1, force=True)
    assert sorted(p.name for p in out.iterdir()) == ["img_000.png", "truth.json"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["busy"]  # no temporary folders left


def test_a_failure_leaves_no_output(tmp_path):
    # A lens too narrow for the board at any detectable size: sample_poses fails mid-run.
    tiny = Lens("tiny", conica.Pinhole(fu=50, fv=50, u0=15.5, v0=11.5, k1=0, k2=0, p1=0, p2=0, k3=0, k4=0, k5=0,
                                       k6=0, size=(32, 24)))
    with pytest.raises(RuntimeError, match="usable poses"):
        render_dataset(tiny, tmp_path / "out", frames=2)
    assert list(tmp_path.iterdir()) == []


def test_load_truth_names_the_bad_field(pinhole_dataset, tmp_path):
    out, _ = pinhole_dataset
    doc = json.loads((out / "truth.json").read_text())
    doc["frames"][1]["corners_px"] = doc["frames"][1]["corners_px"][:-1]
    bad = tmp_path / "truth.json"
    bad.write_text(json.dumps(doc))
    with pytest.raises(TruthFileError, match=r"frames\[1\]\.corners_px"):
        load_truth(bad)
