"""What a calibration writes (conica.calib.output): camera.yaml with stddev
and a calibration block, residuals.csv, corners.json, the console tables.
The numbers in the files are checked against recomputations from the other
files (the CSV residuals give the RMS; the camera and corners give the
residuals)."""

from __future__ import annotations

import csv

import numpy as np
import pytest
from calib_synthetic import lens_observations

import conica
from conica import Checkerboard
from conica.calib import output
from conica.calib.calibrate import calibrate
from conica.calib.corners_io import read_corners_json
from conica.calib.output import frame_table, summary
from conica.camera_file import load_with_extra
from conica.errors import ConicaError
from conica.transforms import transform

BOARD = Checkerboard(9, 6, 0.04)


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    cam, obs, _ = lens_observations("eucm120", seed=2, noise_px=0.3, board=BOARD, views=12)
    obs.frames[3].corners_px[7] += [9.0, 0.0]  # one outlier to report
    out = tmp_path_factory.mktemp("out")
    result = calibrate(obs, model="eucm", out=out)
    return out, result, obs


def test_camera_file_has_stddev_and_calibration_block(written):
    out, result, obs = written
    cam, extra = load_with_extra(out / "camera.yaml")
    np.testing.assert_array_equal(cam.params, result.camera.params)
    assert set(extra["stddev"]) == set(cam.param_names)
    c = extra["calibration"]
    for key in ("rms_px", "sigma_px", "frames_used", "frames_total", "corners_used", "outliers", "solve_s",
                "board", "tool", "date"):
        assert key in c, key
    assert c["board"] == {"type": "checkerboard", "cols": 9, "rows": 6, "square": 0.04}
    assert c["frames_used"] == c["frames_total"] == len(obs.frames)
    assert c["outliers"]["corners"] == 1 and c["tool"].startswith("conica ")


def test_residuals_csv_agrees_with_the_camera_and_the_block(written):
    out, result, obs = written
    with open(out / "residuals.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == obs.num_corners
    inliers = np.array([[float(r["du"]), float(r["dv"])] for r in rows if r["status"] == "inlier"])
    cam, extra = load_with_extra(out / "camera.yaml")
    assert inliers.shape[0] == extra["calibration"]["corners_used"]
    assert np.sqrt(np.mean(np.sum(inliers ** 2, axis=1))) == pytest.approx(extra["calibration"]["rms_px"], abs=1e-6)
    assert np.std(inliers[:, 0]) == pytest.approx(extra["calibration"]["sigma_px"][0], abs=1e-6)
    # A residual is the camera's projection of the posed board minus the corner.
    r = next(r for r in rows if r["status"] == "inlier")
    frame = next(f for f in obs.frames if f.name == r["image"])
    X = transform(result.poses[frame.name], BOARD.points[[int(r["id"])]])
    uv = cam.project(X)[0][0]
    np.testing.assert_allclose(uv - [float(r["u"]), float(r["v"])], [float(r["du"]), float(r["dv"])], atol=1e-5)
    assert [r["status"] for r in rows].count("outlier") == 1


def test_corners_json_holds_the_inputs(written):
    out, _, obs = written
    back = read_corners_json(out / "corners.json")
    assert [f.name for f in back.frames] == [f.name for f in obs.frames]
    np.testing.assert_array_equal(back.frames[3].corners_px, obs.frames[3].corners_px)


def test_console_tables_list_every_frame_and_parameter(written):
    _, result, obs = written
    table = frame_table(result)
    assert len(table.splitlines()) == 1 + len(obs.frames)
    text = summary(result)
    for name in conica.EUCM.param_names:
        assert f"  {name} " in text
    assert "sigma_x" in text and "outliers: 1 corners" in text


def test_a_failed_write_leaves_the_folder_as_it_was(written, tmp_path, monkeypatch):
    _, result, obs = written
    out = tmp_path / "again"
    out.mkdir()
    (out / "camera.yaml").write_text("old camera\n")
    (out / "residuals.csv").write_text("old residuals\n")

    def disk_full(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(output, "save", disk_full)
    with pytest.raises(ConicaError, match="No space left on device"):
        output.write_results(result, obs, out, force=True)
    assert (out / "camera.yaml").read_text() == "old camera\n"
    assert (out / "residuals.csv").read_text() == "old residuals\n"
    assert sorted(p.name for p in out.iterdir()) == ["camera.yaml", "residuals.csv"]
