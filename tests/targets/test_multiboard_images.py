"""Multi-board targets in images: rendered with exact truth (conica.synth),
detected board by board, calibrated as one rigid non-planar target.

The target is a cube corner of three ChArUco boards with marker families of
their own, built here from the geometry alone: board k lies in a face of the
corner with its printed side towards the inside (+z, +x, +y), 3 cm from the
edges. The truth is the renderer's: each corner the camera sees projected
through the true lens at the true pose."""

from __future__ import annotations

import io
import json
from contextlib import redirect_stdout

import numpy as np
import pytest
import yaml

from conica.calib.extract import extract_corners
from conica.camera_file import load
from conica.cli import main
from conica.errors import TargetError
from conica.models import MODELS
from conica.multiboard import MultiBoard
from conica.synth import render_dataset
from conica.synth.render import seen_points
from conica.tag_boards import Charuco
from conica.targets import Checkerboard
from conica.transforms import make_pose

DICTIONARIES = ("4x4_50", "5x5_50", "6x6_50")


def cube_corner(gap: float = 0.03) -> MultiBoard:
    boards, poses = [], []
    for normal, along, dictionary in zip((2, 0, 1), (0, 1, 2), DICTIONARIES):
        board = Charuco(6, 5, 0.04, 0.03, dictionary)
        n, u = np.eye(3)[normal], np.eye(3)[along]
        R = np.column_stack([u, np.cross(-n, u), -n])  # a ChArUco board's printed face is its -z side
        pattern = board.pattern(1)
        rows, cols = pattern.black.shape
        outline = np.array([[pattern.x0 + a * cols * pattern.cell, pattern.y0 + b * rows * pattern.cell, 0.0]
                            for a in (0, 1) for b in (0, 1)]) @ R.T
        t = -outline.min(axis=0) + gap * (1 - n)
        t[normal] = 0.0
        boards.append(board)
        poses.append(make_pose(R, t))
    return MultiBoard(tuple(boards), np.array(poses))


def _run(args):
    out = io.StringIO()
    with redirect_stdout(out):
        rc = main(args)
    return rc, out.getvalue()


def test_a_cube_corner_renders_detects_and_calibrates(tmp_path):
    """Measured (12 views through fisheye185, partial, seed 0): 632 of the
    720 corners the camera sees, none wrong (largest error 0.12 px, mean
    0.029 px), and the calibrated EUCM 0.033 px RMS from the true lens at
    those corners. The command's list of written files names only files it
    wrote (it named camera_eucm.yaml, which only a splined model gets)."""
    target = tmp_path / "cube.yaml"
    target.write_text(yaml.safe_dump(cube_corner().to_dict()))
    rc, _ = _run(["synth", "--lens", "fisheye185", "--target", str(target), "--frames", "12", "--partial",
                  "--out", str(tmp_path / "views")])
    assert rc == 0
    rc, printed = _run(["calibrate", str(tmp_path / "views"), "--target", str(target), "--out",
                        str(tmp_path / "calib"), "--quiet", "--no-cross-validate"])
    assert rc == 0
    written = printed.split(f"wrote {tmp_path / 'calib'}/: ")[1].splitlines()[0].split(", ")
    assert all((tmp_path / "calib" / name).is_file() for name in written), written

    truth = json.loads((tmp_path / "views" / "truth.json").read_text())
    doc = json.loads((tmp_path / "calib" / "corners.json").read_text())
    true_px = {f["image"]: np.array([[np.nan, np.nan] if c is None else c for c in f["corners_px"]], dtype=float)
               for f in truth["frames"]}
    seen = sum(int(np.isfinite(uv).all(axis=1).sum()) for uv in true_px.values())
    errors = []
    for frame in doc["frames"]:
        name = frame["image"].rsplit("/", 1)[-1]
        uv = np.array(frame["corners_px"], dtype=float)
        errors.append(np.linalg.norm(uv - true_px[name][np.array(frame["ids"])], axis=1))
    errors = np.concatenate(errors)
    assert errors.size >= 0.75 * seen and errors.max() < 0.5, (errors.size, seen, errors.max())
    assert errors.mean() <= 0.05
    every_board = {int(i) // 20 for frame in doc["frames"] for i in frame["ids"]}
    assert every_board == {0, 1, 2}

    camera = load(tmp_path / "calib" / "camera.yaml")
    true_camera = MODELS[truth["model"]](size=truth["image_size"], **truth["params"])
    uv = np.concatenate([true_px[f["image"].rsplit("/", 1)[-1]][np.array(f["ids"])] for f in doc["frames"]])
    rays, ok = true_camera.unproject(uv)
    projected, valid = camera.project(rays[ok])
    rms = float(np.sqrt(np.mean(np.sum((projected[valid] - uv[ok][valid]) ** 2, axis=1))))
    assert valid.all() and rms <= 0.05, rms


def test_the_truth_leaves_out_what_the_camera_does_not_see():
    """A board 0.2 m in front of another hides part of it, and a board turned
    away shows its back: those corners have no pixels in the truth."""
    board = Charuco(6, 5, 0.04, 0.03, "4x4_50")
    behind = make_pose(np.eye(3), np.array([0.0, 0.0, 0.2]))
    target = MultiBoard((board, Charuco(6, 5, 0.04, 0.03, "5x5_50")), np.array([make_pose(np.eye(3), np.zeros(3)),
                                                                                 behind]))
    T_cam_target = make_pose(np.eye(3), np.array([-0.12, -0.1, 0.6]))
    seen = seen_points(target, T_cam_target, margin_squares=1)
    assert seen[:20].all()  # the front board
    assert not seen[20:].any()  # wholly behind the front board, which is as large and nearer
    turned = MultiBoard((board,), np.array([make_pose(np.diag([1.0, -1.0, -1.0]), np.zeros(3))]))
    assert not seen_points(turned, T_cam_target, margin_squares=1).any()


@pytest.mark.parametrize("second, problem", [
    (Charuco(6, 5, 0.04, 0.03, "4x4_100"), "both use 4x4 markers"),
    (Checkerboard(5, 4, 0.04), "only AprilGrid and ChArUco boards"),
])
def test_boards_that_cannot_be_told_apart_are_refused(tmp_path, second, problem):
    target = MultiBoard((Charuco(6, 5, 0.04, 0.03, "4x4_50"), second),
                        np.array([make_pose(np.eye(3), np.zeros(3)), make_pose(np.eye(3), np.array([0, 0.3, 0]))]))
    image = tmp_path / "a.png"
    image.write_bytes(b"")
    with pytest.raises(TargetError, match=problem):
        extract_corners([image], target, use_cache=False, quiet=True, log=lambda m: None)


#: Issue 15: "Renders with a bow of 0.5 mm: recovered to within 0.02 mm, and the
#: projection error against the true lens as without a bow"; a bow per board (b_x, b_y), metres.
BOARD_BOWS = np.array([[0.0005, -0.0003], [-0.0004, 0.0005], [0.0003, 0.0003]])


def test_a_cube_corner_whose_boards_bow_calibrates_to_each_bow(tmp_path):
    """The render above with each board bent by its own bow (render_dataset's
    (K, 2)), at 2 x 2 sub-pixels (the bent boards' ray steps made the 3 x 3
    render take 320 s on 2 loaded cores): every board's bow recovered to
    0.02 mm, and the lens to the same 0.05 px as the flat cube corner above.
    Measured at 3 x 3: bows within 0.009 mm (+- 0.005 to 0.009 mm), the
    lens 0.014 px RMS from the truth at the detected corners."""
    target = cube_corner()
    truth = render_dataset("fisheye185", tmp_path / "views", frames=12, board=target, partial=True, bow=BOARD_BOWS,
                           supersample=2)
    np.testing.assert_array_equal(truth.bow, BOARD_BOWS)
    written = json.loads((tmp_path / "views" / "truth.json").read_text())
    np.testing.assert_array_equal(written["board_bow_m"], BOARD_BOWS)
    (tmp_path / "cube.yaml").write_text(yaml.safe_dump(target.to_dict()))
    rc, printed = _run(["calibrate", str(tmp_path / "views"), "--target", str(tmp_path / "cube.yaml"), "--out",
                        str(tmp_path / "calib"), "--quiet", "--no-cross-validate"])
    assert rc == 0
    assert "board 2 (" in printed
    block = yaml.safe_load((tmp_path / "calib" / "camera.yaml").read_text())["calibration"]
    bows = np.array([[b["b_x_m"], b["b_y_m"]] for b in block["board_bow"]])
    assert np.abs(bows - BOARD_BOWS).max() < 0.02e-3, bows

    camera = load(tmp_path / "calib" / "camera.yaml")
    doc = json.loads((tmp_path / "calib" / "corners.json").read_text())
    true_px = {f.image: f.corners_px for f in truth.frames}
    uv = np.concatenate([true_px[f["image"].rsplit("/", 1)[-1]][np.array(f["ids"])] for f in doc["frames"]])
    rays, ok = truth.camera.unproject(uv)
    projected, valid = camera.project(rays[ok])
    rms = float(np.sqrt(np.mean(np.sum((projected[valid] - uv[ok][valid]) ** 2, axis=1))))
    assert valid.all() and rms <= 0.05, rms
