"""Inputs built to hurt (issue 10, items 8 and 9): each ends in the library's
own named error within a second, with nothing left behind, or, where the
input is legitimate after all, is read correctly.

Cases whose old behaviour was to read without end (``/dev/zero``) or to block
(a FIFO) run in a child process with a memory limit and a timeout, so a
regression fails the test instead of the machine.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import cv2
import numpy as np
import pytest

import conica
from conica import Checkerboard
from conica.calib.corners_io import read_corner_files, read_corners_json, read_dsc
from conica.cli import main
from conica.errors import CameraFileError, ConicaError, CornerFileError, InputError, TargetError

#: "within a second": the bound every refusal here must meet.
PROMPT_S = 1.0
#: Address space of a child process: enough to import conica, far less than
#: an unbounded read would take.
CHILD_ADDRESS_SPACE = 3 << 30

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


def _refused_promptly(error_type, call, *args):
    """The error ``call(*args)`` raises, checked to be ``error_type`` and prompt."""
    start = time.perf_counter()
    with pytest.raises(error_type) as e:
        call(*args)
    assert time.perf_counter() - start < PROMPT_S
    return e.value


def _run_child(code: str, timeout: float = 20.0):
    """``(returncode, stdout, stderr, seconds)`` of ``python -c code`` with a
    bounded address space; a child that outlives ``timeout`` is killed."""
    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (CHILD_ADDRESS_SPACE, CHILD_ADDRESS_SPACE))

    start = time.perf_counter()
    try:
        done = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True,
                              timeout=timeout, preexec_fn=limit)
    except subprocess.TimeoutExpired:
        pytest.fail(f"the child process was still running after {timeout} s")
    return done.returncode, done.stdout, done.stderr, time.perf_counter() - start


# --- camera files ------------------------------------------------------------------

def test_a_yaml_alias_bomb_as_params_is_refused(tmp_path):
    # 10**9 floats by reference; the old reader built them cheaply, then wrote them all into its message.
    lines = ["a0: &a0 [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]"]
    lines += [f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 10) + "]" for k in range(1, 9)]
    path = _write(tmp_path / "bomb.yaml", "model: eucm\nimage_size: [640, 480]\nbomb:\n"
                  + "".join(f"  {line}\n" for line in lines) + "params: *a8\n")
    rc, out, err, seconds = _run_child(f"""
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
    err = _refused_promptly(CameraFileError, conica.load, path)
    assert str(path) in str(err) and "bytes" in str(err)


def test_the_error_message_of_a_huge_value_stays_short(tmp_path):
    path = _write(tmp_path / "long.yaml", EUCM_FILE.replace("[1296, 966]", "[" + ", ".join(["1"] * 20000) + "]"))
    err = _refused_promptly(CameraFileError, conica.load, path)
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
    err = _refused_promptly(CameraFileError, conica.load, path)
    assert str(path) in str(err) and "UTF-8" in str(err)


@pytest.mark.parametrize("value", ["[eucm]", "{name: eucm}", "3"])
def test_a_model_that_is_not_a_name_is_refused(tmp_path, value):
    path = _write(tmp_path / "cam.yaml", EUCM_FILE.replace("model: eucm", f"model: {value}"))
    err = _refused_promptly(CameraFileError, conica.load, path)
    assert err.field == "model"


def test_deeply_nested_yaml_is_refused(tmp_path):
    path = _write(tmp_path / "deep.yaml", EUCM_FILE + "notes: " + "[" * 5000 + "]" * 5000 + "\n")
    err = _refused_promptly(CameraFileError, conica.load, path)
    assert str(path) in str(err) and "nested" in str(err)


def test_an_image_size_beyond_any_image_is_refused(tmp_path):
    path = _write(tmp_path / "cam.yaml", EUCM_FILE.replace("[1296, 966]", f"[{2 ** 70}, 966]"))
    assert _refused_promptly(CameraFileError, conica.load, path).field == "image_size"


@pytest.mark.parametrize("special", ["/dev/zero", "fifo"])
def test_a_device_or_fifo_as_the_camera_file_is_refused(tmp_path, special):
    if special == "fifo":
        special = str(tmp_path / "camera.yaml")
        os.mkfifo(special)
    rc, out, err, seconds = _run_child(f"""
        import conica
        try:
            conica.load({special!r})
        except conica.CameraFileError as e:
            print("refused:", e)
    """)
    assert rc == 0 and out.startswith("refused:") and special in out, err
