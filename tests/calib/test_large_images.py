"""Large images (issue 10, item 7): the board is found in a reduced copy and
refined at full resolution, so OpenCV's detectors never see more than
DETECT_MAX_SIDE pixels a side; and the number of detection threads follows
from the memory free. The 48 MP measurement is benchmarks/bench_detect_large.py."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from calib_render import small_board_image

from conica import Checkerboard
from conica.calib import detect as detect_module
from conica.calib import extract as extract_module
from conica.calib.cache import DetectionCache
from conica.calib.detect import DETECT_MAX_SIDE, detect_checkerboard, working_size
from conica.calib.extract import extract_corners

BOARD = Checkerboard(9, 6, 0.03)
#: small_board_image (384 x 288) enlarged 6 times: 2304 x 1728, beyond DETECT_MAX_SIDE.
ENLARGE = 6
#: The blur of the enlarged image, px: the optics of a dense sensor (at
#: this blur the classic detector no longer finds the board in it).
BLUR_PX = 2.0 * ENLARGE


@pytest.fixture(scope="module")
def large():
    """``(true corners, image, mean error of the detection in the 384 x 288
    original, in the enlarged image's pixels)``."""
    truth, small = small_board_image(BOARD, 20.0)
    h, w = small.shape
    big = cv2.GaussianBlur(cv2.resize(small, (w * ENLARGE, h * ENLARGE), interpolation=cv2.INTER_CUBIC), (0, 0),
                           BLUR_PX)
    original_error = np.linalg.norm(detect_checkerboard(small, BOARD).corners_px - truth, axis=1).mean()
    return (truth + 0.5) * ENLARGE - 0.5, big, original_error * ENLARGE


@pytest.mark.parametrize("size,expected", [
    ((2048, 1536), (2048, 1536)), ((640, 480), (640, 480)), ((2049, 100), (1024, 50)),
    ((8000, 6000), (2000, 1500)), ((7999, 5333), (2000, 1333)), ((100, 40000), (3, 1250))])
def test_the_working_size_halves_the_image_until_it_fits(size, expected):
    assert working_size(*size) == expected
    assert max(expected) <= DETECT_MAX_SIDE


def test_a_large_image_is_searched_in_a_reduced_copy_and_refined_at_full_resolution(large, monkeypatch):
    truth, big, original_error = large
    seen = []
    for name in ("findChessboardCorners", "findChessboardCornersSB"):
        real = getattr(cv2, name)
        monkeypatch.setattr(detect_module.cv2, name,
                            lambda image, *a, _real=real, **k: seen.append(image.shape) or _real(image, *a, **k))
    det = detect_checkerboard(big, BOARD)
    assert seen and max(max(s) for s in seen) <= DETECT_MAX_SIDE
    assert det is not None
    # Refined at full resolution: at least as accurate as the board found in the original.
    error = np.linalg.norm(det.corners_px - truth, axis=1).mean()
    assert error < original_error, (error, original_error)


def test_the_threads_follow_from_the_memory_free(large, tmp_path, monkeypatch):
    big = large[1].copy()
    paths = []
    for k in range(3):
        big[0, k] = 7  # three distinct files
        paths.append(tmp_path / f"big{k}.png")
        cv2.imwrite(str(paths[-1]), big)
    monkeypatch.setattr(extract_module, "available_memory", lambda: 64 << 20)
    threads = []
    real_pool = extract_module.ThreadPoolExecutor
    monkeypatch.setattr(extract_module, "ThreadPoolExecutor",
                        lambda max_workers: threads.append(max_workers) or real_pool(max_workers))
    messages = []
    obs = extract_corners(paths, BOARD, jobs=4, cache=DetectionCache(tmp_path / "cache"), quiet=True,
                          log=messages.append)
    assert len(obs.frames) == 3
    assert threads == [] and any("1 of 4 threads" in m for m in messages), (threads, messages)
