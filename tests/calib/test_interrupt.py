"""Ctrl-C during detection (issue 10, item 6): the command stops promptly
(queued images are not detected), keeps every finished detection in the
cache, and exits 130 with one line and no traceback."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import cv2
import pytest
from calib_render import small_board_image

from conica import Checkerboard

IMAGES = 40
#: Each detection in the child is slowed to this, so that the run is long
#: enough to interrupt (40 images on 2 threads: 20 s).
DETECT_S = 1.0
#: From SIGINT to exit: the detections running on the two threads finish
#: (one DETECT_S each), nothing else; the rest is room for a loaded machine
#: (2.03 s were measured with 0.3 s detections under three test runs on 2
#: cores), far below the 18 s the queue left would take.
PROMPT_S = 5.0


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    d = tmp_path_factory.mktemp("interrupt")
    _, image = small_board_image(Checkerboard(9, 6, 0.03), 15.0)
    for k in range(IMAGES):
        image[0, 0] = k  # each file distinct, so none is a cache hit of another
        cv2.imwrite(str(d / f"view{k:02d}.png"), image)
    return d


CHILD = """
    import sys, time
    from conica import cli
    from conica.calib import extract
    real = extract.detect_target

    def slow(gray, board):
        time.sleep({delay})
        result = real(gray, board)
        with open({marker!r}, "a") as f:
            f.write("done\\n")
        return result

    extract.detect_target = slow
    sys.exit(cli.main(["calibrate", {folder!r}, "--cols", "9", "--rows", "6", "--square", "0.03",
                       "--out", {out!r}, "--jobs", "2", "--quiet"]))
"""


def count_lines(path: Path) -> int:
    return len(path.read_text().splitlines()) if path.exists() else 0


def test_ctrl_c_stops_promptly_keeps_the_finished_detections_and_exits_130(folder, tmp_path):
    marker, cache = tmp_path / "detected.txt", tmp_path / "cache"
    code = textwrap.dedent(CHILD).format(delay=DETECT_S, marker=str(marker), folder=str(folder),
                                         out=str(tmp_path / "out"))
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, env={**os.environ, "CONICA_CACHE_DIR": str(cache)})
    try:
        deadline = time.monotonic() + 60
        while count_lines(marker) < 4 and child.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        assert child.poll() is None, "the child ended before it could be interrupted"
        done_before = count_lines(marker)
        child.send_signal(signal.SIGINT)
        sent = time.monotonic()
        out, err = child.communicate(timeout=60)
        seconds = time.monotonic() - sent
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert child.returncode == 130, err
    assert err.strip().splitlines() == ["conica calibrate: interrupted"], err
    assert seconds < PROMPT_S
    detected = count_lines(marker)
    assert detected < IMAGES, "the queued images were detected after Ctrl-C"
    entries = list((cache / "detections").rglob("*.json"))
    assert done_before <= len(entries) == detected, "every finished detection is kept in the cache"
    assert not (tmp_path / "out").exists()
