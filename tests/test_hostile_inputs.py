"""Inputs built to hurt (issue 10, items 8 and 9): camera files, boards,
corner files and virtual views. Each ends in the library's own named error
within a second, with nothing left behind, or, where the input is legitimate
after all, is read correctly. Images: tests/calib/test_hostile_images.py."""

from __future__ import annotations

import os
import time
from pathlib import Path

import cv2
import numpy as np
import pytest
from hostile import PROMPT_S, refused_promptly, run_child

import conica
from conica import Checkerboard
from conica.calib.corners_io import read_corner_files, read_corners_json, read_dsc
from conica.cli import main
from conica.errors import CameraFileError, CornerFileError, InputError, TargetError

EUCM_FILE = """\
model: eucm
image_size: [1296, 966]
params:
  fu: 370.0
  fv: 370.5
  u0: 647.5
  v0: 482.5
  alpha: 0.63
  beta: 1.02
"""


def _write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


# --- camera files ------------------------------------------------------------------

def test_a_yaml_alias_bomb_as_params_is_refused(tmp_path):
    # 10**9 floats by reference; the old reader built them cheaply, then wrote them all into its message.
    lines = ["a0: &a0 [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]"]
    lines += [f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 10) + "]" for k in range(1, 9)]
    path = _write(tmp_path / "bomb.yaml", "model: eucm\nimage_size: [640, 480]\nbomb:\n"
                  + "".join(f"  {line}\n" for line in lines) + "params: *a8\n")
    rc, out, err, seconds = run_child(f"""
        import conica
        try:
            conica.load({str(path)!r})
        except conica.CameraFileError as e:
            print("refused:", e)
    """)
    assert rc == 0 and out.startswith("refused:") and "alias" in out, err
    assert len(out) < 400


def test_a_huge_camera_file_is_refused_before_parsing(tmp_path):
    # A valid camera followed by 8 MiB of notes: the old reader parsed all of it (about 1 s a MiB).
    path = _write(tmp_path / "big.yaml", EUCM_FILE + "notes:\n" + "  - 1.0\n" * (1 << 20))
    err = refused_promptly(CameraFileError, conica.load, path)
    assert str(path) in str(err) and "bytes" in str(err)


def test_the_error_message_of_a_huge_value_stays_short(tmp_path):
    path = _write(tmp_path / "long.yaml", EUCM_FILE.replace("[1296, 966]", "[" + ", ".join(["1"] * 5000) + "]"))
    err = refused_promptly(CameraFileError, conica.load, path)
    assert err.field == "image_size" and len(str(err)) < 400


@pytest.mark.parametrize("text", ["1e3", "1E3", "+1e3", "1.0e3", "1e+3"])
def test_an_exponent_without_a_dot_or_sign_is_a_number(tmp_path, text):
    # YAML 1.2 reads these as floats; PyYAML's YAML 1.1 rules read them as strings.
    path = _write(tmp_path / "cam.yaml", EUCM_FILE.replace("fu: 370.0", f"fu: {text}").replace("alpha: 0.63",
                                                                                              "alpha: 1e-5"))
    cam = conica.load(path)
    assert cam.params[0] == 1000.0 and cam.params[4] == 1e-5


def test_a_jpeg_as_the_camera_file_is_refused(tmp_path):
    ok, jpeg = cv2.imencode(".jpg", np.full((32, 32, 3), 90, np.uint8))
    path = tmp_path / "photo.yaml"
    path.write_bytes(jpeg.tobytes())
    err = refused_promptly(CameraFileError, conica.load, path)
    assert str(path) in str(err) and "UTF-8" in str(err)


@pytest.mark.parametrize("value", ["[eucm]", "{name: eucm}", "3"])
def test_a_model_that_is_not_a_name_is_refused(tmp_path, value):
    path = _write(tmp_path / "cam.yaml", EUCM_FILE.replace("model: eucm", f"model: {value}"))
    err = refused_promptly(CameraFileError, conica.load, path)
    assert err.field == "model"


def test_deeply_nested_yaml_is_refused(tmp_path):
    path = _write(tmp_path / "deep.yaml", EUCM_FILE + "notes: " + "[" * 5000 + "]" * 5000 + "\n")
    err = refused_promptly(CameraFileError, conica.load, path)
    assert str(path) in str(err) and "nested" in str(err)


def test_an_image_size_beyond_any_image_is_refused(tmp_path):
    path = _write(tmp_path / "cam.yaml", EUCM_FILE.replace("[1296, 966]", f"[{2 ** 70}, 966]"))
    assert refused_promptly(CameraFileError, conica.load, path).field == "image_size"


@pytest.mark.parametrize("special", ["/dev/zero", "fifo"])
def test_a_device_or_fifo_as_the_camera_file_is_refused(tmp_path, special):
    if special == "fifo":
        special = str(tmp_path / "camera.yaml")
        os.mkfifo(special)
    rc, out, err, seconds = run_child(f"""
        import conica
        try:
            conica.load({special!r})
        except conica.CameraFileError as e:
            print("refused:", e)
    """)
    assert rc == 0 and out.startswith("refused:") and special in out, err


# --- boards ----------------------------------------------------------------------

@pytest.mark.parametrize("cols,rows,square", [
    (100000, 100000, 0.03), (8.9, 6, 0.03), (8, 6.0, 0.03), (True, 6, 0.03), (9, 6, float("inf")),
    (9, 6, float("nan")), (9, 6, -0.03), (9, 6, "0.03"), (1, 6, 0.03)])
def test_a_board_that_cannot_exist_is_refused(cols, rows, square):
    refused_promptly(TargetError, Checkerboard, cols, rows, square)


def test_a_board_keeps_whole_numbers_as_python_ints():
    board = Checkerboard(np.int64(9), np.int32(6), np.float32(0.03))
    assert (type(board.cols), type(board.rows), type(board.square)) == (int, int, float)
    assert board == Checkerboard(9, 6, float(np.float32(0.03)))


@pytest.mark.parametrize("args,words", [
    (["--cols", "100000", "--rows", "100000", "--square", "0.03"], "corners"),
    (["--cols", "9", "--rows", "6", "--square", "inf"], "square"),
])
def test_the_command_refuses_such_a_board_in_one_line(tmp_path, capsys, args, words):
    cv2.imwrite(str(tmp_path / "a.png"), np.zeros((48, 64), np.uint8))
    start = time.perf_counter()
    assert main(["calibrate", str(tmp_path / "a.png"), *args, "--out", str(tmp_path / "out"), "--quiet",
                 "--no-cache"]) == 2
    assert time.perf_counter() - start < PROMPT_S
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and words in err
    assert not (tmp_path / "out").exists()


# --- corner files --------------------------------------------------------------

def _corners_doc(**frame) -> dict:
    doc = {"format": "conica-corners", "version": 1, "image_size": [640, 480],
           "board": {"type": "checkerboard", "cols": 3, "rows": 2, "square": 0.01},
           "frames": [{"image": "a.png", "ids": [0, 1, 2], "corners_px": [[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]]}]}
    doc["frames"][0].update(frame)
    return doc


def _corners_file(tmp_path: Path, doc) -> Path:
    import json

    path = tmp_path / "corners.json"
    path.write_text(json.dumps(doc) if not isinstance(doc, str) else doc)
    return path


@pytest.mark.parametrize("frame,field", [
    ({"ids": [0, 1, 2 ** 70]}, "ids"), ({"ids": [0, 1.5, 2]}, "ids"), ({"ids": [0, 1.0, 2]}, "ids"),
    ({"ids": [0, True, 2]}, "ids"), ({"ids": ["0", "1", "2"]}, "ids"), ({"ids": 7}, "ids"),
    ({"corners_px": [["1", "2"], [3, 4], [5, 6]]}, "corners_px"), ({"corners_px": [[1, 2], [3, 4], [5]]}, "corners_px"),
    ({"corners_px": [[1, 2], [3, 4], [5, 10 ** 400]]}, "corners_px"), ({"image": ["a.png"]}, "image")])
def test_a_corner_frame_with_bad_values_is_refused(tmp_path, frame, field):
    path = _corners_file(tmp_path, _corners_doc(**frame))
    err = refused_promptly(CornerFileError, read_corners_json, path)
    assert str(path) in str(err) and f"frames[0].{field}" in str(err)


@pytest.mark.parametrize("board", [
    {"type": "checkerboard", "cols": 8.9, "rows": 6, "square": 0.01},
    {"type": "checkerboard", "cols": 100000, "rows": 100000, "square": 0.01},
    {"type": "checkerboard", "cols": 3, "rows": 2, "square": "1e400"},
    {"type": "checkerboard", "cols": 3, "rows": 2, "square": 1e400}])
def test_a_corner_file_board_that_cannot_exist_is_refused(tmp_path, board):
    doc = _corners_doc()
    doc["board"] = board
    path = _corners_file(tmp_path, doc)
    err = refused_promptly(CornerFileError, read_corners_json, path)
    assert str(path) in str(err) and "board" in str(err)


@pytest.mark.parametrize("text", ["[" * 100000 + "]" * 100000, '{"format": "conica-corners", "frames": [7]}',
                                  '{"format": "conica-corners", "version": 1, "image_size": [640, 480], '
                                  '"board": {"type": "checkerboard", "cols": 3, "rows": 2, "square": 0.01}, '
                                  '"frames": [7]}'])
def test_a_corner_file_of_the_wrong_shape_is_refused(tmp_path, text):
    path = _corners_file(tmp_path, text)
    assert str(path) in str(refused_promptly(CornerFileError, read_corners_json, path))


def test_a_non_utf8_corner_file_is_refused(tmp_path):
    path = tmp_path / "corners.json"
    path.write_bytes(b'{"format": "conica-corners\xff"}')
    assert "UTF-8" in str(refused_promptly(CornerFileError, read_corners_json, path))


DSC = "0,3,4,10.0\nt25h7,2.0\n" + "".join(f"-1,{k % 3},{k // 3},{0.5 + k % 3},{0.5 + k // 3},0\n" for k in range(6))


@pytest.mark.parametrize("old,new", [
    ("0,3,4,10.0", "0,100001,100001,10.0"), ("0,3,4,10.0", "0,-3,4,10.0"), ("0,3,4,10.0", "0,3,4,inf"),
    ("-1,1,0,", f"-1,{2 ** 70},0,"), ("-1,1,0,1.5", "-1,1,0,nan"), ("0,3,4,10.0", "0,2,2,10.0")])
def test_a_dsc_target_that_cannot_be_a_board_is_refused(tmp_path, old, new):
    path = tmp_path / "t.dsc"
    assert old in DSC
    path.write_text(DSC.replace(old, new, 1))
    assert str(path) in str(refused_promptly(CornerFileError, read_dsc, path))


ORPC = "filename: a.png\nwidth: 640\nheight: 480\nnum_corners: 1\nencoding: ascii\n0,0,1,100.5,200.25\n"


@pytest.mark.parametrize("old,new", [
    ("filename: a.png", "filename: "), ("filename: a.png", "filename: ../x/a.png"), ("width: 640", "width: -640"),
    ("width: 640", f"width: {2 ** 70}"), ("100.5", "nan"), ("0,0,1,", f"0,{2 ** 70},1,")])
def test_an_orpc_file_with_bad_values_is_refused(tmp_path, old, new):
    (tmp_path / "t.dsc").write_text(DSC)
    path = tmp_path / "a.orpc"
    path.write_text(ORPC.replace(old, new, 1))
    assert str(path) in str(refused_promptly(CornerFileError, read_corner_files, [path]))


# --- virtual views ---------------------------------------------------------------

@pytest.fixture
def undistort_setup(tmp_path):
    camera = conica.EUCM(fu=120.0, fv=120.0, u0=79.5, v0=59.5, alpha=0.6, beta=1.0, size=(160, 120))
    camera_file = tmp_path / "camera.yaml"
    conica.save(camera, camera_file)
    image = tmp_path / "a.png"
    cv2.imwrite(str(image), np.zeros((120, 160), np.uint8))
    return camera_file, image, tmp_path / "out"


def test_an_output_size_beyond_any_view_is_refused_leaving_nothing(undistort_setup, capsys):
    camera_file, image, out = undistort_setup
    start = time.perf_counter()
    assert main(["undistort", str(camera_file), str(image), "--size", "100000x100000", "--out", str(out)]) == 2
    assert time.perf_counter() - start < PROMPT_S
    assert "100000" in capsys.readouterr().err
    assert not out.exists()


def test_a_camera_size_beyond_any_view_is_refused_leaving_nothing(undistort_setup, capsys):
    camera_file, image, out = undistort_setup
    camera_file.write_text(camera_file.read_text().replace("[160, 120]", "[100000, 100000]"))
    start = time.perf_counter()
    assert main(["undistort", str(camera_file), str(image), "--out", str(out)]) == 2
    assert time.perf_counter() - start < PROMPT_S
    assert "100000" in capsys.readouterr().err
    assert not out.exists()


def test_maps_larger_than_the_free_memory_are_refused(undistort_setup, monkeypatch):
    from conica import rectify

    monkeypatch.setattr(rectify, "available_memory", lambda: 1 << 20)
    camera = conica.load(undistort_setup[0])
    with pytest.raises(InputError, match="memory"):
        rectify.rectify_maps(camera, rectify.PinholeView(size=(1000, 1000), fov_deg=90))


def test_dev_zero_as_an_image_to_undistort_is_skipped_with_the_reason(undistort_setup, capsys):
    camera_file, image, out = undistort_setup
    assert main(["undistort", str(camera_file), "/dev/zero", str(image), "--out", str(out)]) == 0
    assert "skipping /dev/zero: cannot read the file: it is a character device" in capsys.readouterr().err
