"""Images built to hurt (issue 10, items 8 and 9): devices, FIFOs and file
names that are not UTF-8 end in a named error or a named skip, promptly."""

from __future__ import annotations

import os
import time
from pathlib import Path

import cv2
from calib_render import small_board_image
from hostile import PROMPT_S, run_child

from conica import Checkerboard
from conica.cli import main


def _board_images(folder: Path, count: int = 4) -> list:
    board = Checkerboard(9, 6, 0.03)
    paths = []
    for k in range(count):
        path = folder / f"view{k}.png"
        cv2.imwrite(str(path), small_board_image(board, [10.0, 25.0, -20.0, -8.0][k % 4])[1])
        paths.append(path)
    return paths


def test_dev_zero_and_a_fifo_among_the_images_are_skipped_by_name(tmp_path):
    images = _board_images(tmp_path, 1)
    fifo = tmp_path / "camera_stream.png"
    os.mkfifo(fifo)
    rc, out, err, seconds = run_child(f"""
        from pathlib import Path
        from conica import Checkerboard
        from conica.calib.cache import DetectionCache
        from conica.calib.extract import extract_corners
        obs = extract_corners([Path("/dev/zero"), Path({str(fifo)!r}), Path({str(images[0])!r})],
                              Checkerboard(9, 6, 0.03), cache=DetectionCache(Path({str(tmp_path / "cache")!r})),
                              quiet=True, jobs=1, log=lambda m: None)
        print(len(obs.frames))
        for name, why in sorted(obs.skipped.items()):
            print(name, "|", why)
    """)
    assert rc == 0, err
    lines = out.splitlines()
    assert lines[0] == "1"
    assert lines[1].startswith("/dev/zero |") and "character device" in lines[1]
    assert lines[2].startswith(f"{fifo} |") and "FIFO" in lines[2]


def test_dev_zero_is_not_an_image_to_read(tmp_path):
    rc, out, err, seconds = run_child("""
        from conica.calib.images import read_gray
        from conica.errors import ImageReadError
        try:
            read_gray("/dev/zero")
        except ImageReadError as e:
            print("refused:", e)
    """)
    assert rc == 0 and out.startswith("refused: /dev/zero") and "character device" in out, err


def test_a_file_name_that_is_not_utf8_is_named_before_any_work(tmp_path, capsys):
    images = _board_images(tmp_path)
    bad = os.path.join(os.fsencode(tmp_path), b"view\xff.png")
    with open(bad, "wb") as f:
        f.write(images[0].read_bytes()[:-1] + b"\x00")  # another file, still an image
    out = tmp_path / "out"
    start = time.perf_counter()
    assert main(["calibrate", str(tmp_path), "--cols", "9", "--rows", "6", "--square", "0.03", "--out", str(out),
                 "--quiet", "--no-cache"]) == 2
    assert time.perf_counter() - start < PROMPT_S
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "view\\xff.png" in err and "UTF-8" in err
    assert not out.exists()
