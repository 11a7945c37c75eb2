"""The jy stereo pair (../shared/data/opencv_fisheye_stereo_jy, 34 pairs):
its rig calibrated once per session (UCM-D, as docs/results.md: the
parametric model whose contiguous halves of jy agree best) and the
detected corners of both cameras by pair name; skipped without the data."""

import os
from pathlib import Path

import pytest

from conica.calib.calibrate import load_observations
from conica.calib.rig_calibrate import calibrate_rig
from conica.targets import Checkerboard

#: ../shared/data beside the repository, or $CONICA_DATA, as tests/conftest.py's data_dir
DATA = Path(os.environ["CONICA_DATA"]) if "CONICA_DATA" in os.environ else \
    Path(__file__).resolve().parents[2].parent / "shared" / "data"
JY = DATA / "opencv_fisheye_stereo_jy"
#: the board of the jy pairs (data README: OpenCV's fisheye stereo test, 8 x 6 corners of 24.4 mm)
JY_BOARD = Checkerboard(8, 6, 0.0244)


@pytest.fixture(scope="session")
def jy():
    """(rig, {pair name: (left Frame, right Frame)}) of the jy data."""
    if not (JY / "left").is_dir() or not (JY / "right").is_dir():
        pytest.skip(f"no jy stereo data in {JY}")
    rig = calibrate_rig({"left": [JY / "left"], "right": [JY / "right"]}, JY_BOARD, "ucmd", quiet=True,
                        log=lambda message: None).rig
    left, right = (load_observations([JY / side], JY_BOARD, quiet=True, log=lambda m: None) for side in
                   ("left", "right"))
    by_name = {os.path.basename(f.name): f for f in right.frames}
    pairs = {os.path.basename(f.name): (f, by_name[os.path.basename(f.name)]) for f in left.frames
             if os.path.basename(f.name) in by_name}
    return rig, pairs
