"""``conica convert``: format to format (detected from the content), model
conversion with its report, refusals and the output rules (no overwrite
without --force, never the input, nothing written on an error)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

import conica
from conica.cli import main
from conica.formats import basalt, colmap, kalibr, read_cameras

UCM = conica.UCM(fu=768.6, fv=768.0, u0=511.5, v0=383.5, xi=0.8, size=(1024, 768))
EUCM = conica.EUCM(fu=298.0, fv=297.7, u0=650.2, v0=483.8, alpha=0.63, beta=1.02, size=(1296, 966))


def test_basalt_rig_to_kalibr_keeps_every_camera_and_pose(tmp_path, data_dir, capsys):
    source = data_dir / "tumvi_euroc_aprilgrid_frames" / "reference_basalt" / "euroc_ds_calib.json"
    out = tmp_path / "camchain.yaml"
    assert main(["convert", str(source), "--to", "kalibr", "--out", str(out)]) == 0
    assert "wrote 2 cameras (basalt -> kalibr)" in capsys.readouterr().out
    for a, b in zip(basalt.read(source), kalibr.read(out)):
        assert a.camera == b.camera
        np.testing.assert_allclose(a.T_cam_rig, b.T_cam_rig, atol=1e-15)


def test_model_conversion_reports_and_writes(tmp_path, capsys):
    source = tmp_path / "ucm.yaml"
    conica.save(UCM, source)
    out = tmp_path / "cameras.txt"
    assert main(["convert", str(source), "--model", "eucm", "--to", "colmap", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "ucm -> eucm (exact)" in printed
    rms = float(re.search(r"RMS (\S+) px", printed).group(1))
    assert rms < 1e-9
    (camera,) = colmap.read(out)
    fu, fv, u0, v0, xi = UCM.params
    np.testing.assert_allclose(camera.camera.params, [fu / (1 + xi), fv / (1 + xi), u0, v0, xi / (1 + xi), 1.0],
                               rtol=1e-14)


def test_fit_to_kb4_for_ros(tmp_path, capsys):
    source = tmp_path / "eucm.yaml"
    conica.save(EUCM, source)
    out = tmp_path / "camera_info.yaml"
    assert main(["convert", str(source), "--model", "kb4", "--fov", "92.5", "--to", "ros", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "eucm -> kb4 (fitted) over 92.5 deg" in printed and "worst" in printed
    assert read_cameras(out)[1][0].camera.model == "kb4"


@pytest.mark.parametrize("model", list(conica.MODELS))
def test_every_model_a_format_cannot_hold_is_refused_with_its_nearest(model, tmp_path, capsys):
    # Every registered model, the splined one included, names a model the format holds.
    fixture = json.loads((Path(__file__).resolve().parents[1] / "fixtures" / "models.json").read_text())
    sample = fixture["models"][model]["samples"][0]
    source = tmp_path / "camera.yaml"
    conica.save(conica.MODELS[model].from_params(sample["params"], size=sample["size"]), source)
    out = tmp_path / "cam.yaml"
    code = main(["convert", str(source), "--to", "kalibr", "--out", str(out)])
    err = capsys.readouterr().err
    if model in ("eucm", "ucm", "ds", "kb4", "pinhole", "fov", "ucmd"):
        assert code == 0 or "kalibr cannot hold" in err
    else:
        assert code == 2 and f"kalibr cannot hold a {model} camera" in err and "--model eucm" in err
        assert not out.exists()


def test_a_format_that_cannot_hold_the_model_is_refused_and_nothing_written(tmp_path, capsys):
    source = tmp_path / "eucm.yaml"
    conica.save(EUCM, source)
    out = tmp_path / "camera_info.yaml"
    assert main(["convert", str(source), "--to", "ros", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "ros cannot hold a eucm camera" in err and "--model kb4" in err
    assert not out.exists()


def test_output_rules(tmp_path, capsys):
    source = tmp_path / "eucm.yaml"
    conica.save(EUCM, source)
    before = source.read_bytes()
    assert main(["convert", str(source), "--to", "conica", "--out", str(source), "--force"]) == 2
    assert "is the input" in capsys.readouterr().err and source.read_bytes() == before
    out = tmp_path / "out.txt"
    out.write_text("keep me")
    assert main(["convert", str(source), "--to", "colmap", "--out", str(out)]) == 2
    assert "--force" in capsys.readouterr().err and out.read_text() == "keep me"
    assert main(["convert", str(source), "--to", "colmap", "--out", str(out), "--force"]) == 0
    assert colmap.read(out)[0].camera == EUCM


@pytest.mark.parametrize("text", ["", "hello: world\n", "cam0:\n  camera_model: pinhole\n  intrinsics: [1, 2]\n"])
def test_bad_input_names_the_file(tmp_path, capsys, text):
    source = tmp_path / "in.yaml"
    source.write_text(text)
    out = tmp_path / "out.yaml"
    assert main(["convert", str(source), "--to", "kalibr", "--out", str(out)]) == 2
    assert str(source) in capsys.readouterr().err and not out.exists()


def test_one_camera_of_a_rig(tmp_path, data_dir, capsys):
    source = data_dir / "tumvi_euroc_aprilgrid_frames" / "reference_basalt" / "euroc_ds_calib.json"
    out = tmp_path / "cam1.yaml"
    assert main(["convert", str(source), "--camera", "1", "--to", "conica", "--out", str(out)]) == 0
    assert conica.load(out) == basalt.read(source)[1].camera
    assert main(["convert", str(source), "--to", "conica", "--out", str(tmp_path / "both.yaml")]) == 2
    assert "holds one camera a file, got 2" in capsys.readouterr().err
    assert main(["convert", str(source), "--camera", "2", "--to", "conica", "--out", str(out), "--force"]) == 2


def test_fov_without_model_is_refused(tmp_path, capsys):
    source = tmp_path / "eucm.yaml"
    conica.save(EUCM, source)
    assert main(["convert", str(source), "--fov", "90", "--to", "kalibr", "--out", str(tmp_path / "k.yaml")]) == 2
    assert "give --model too" in capsys.readouterr().err and not (tmp_path / "k.yaml").exists()


def test_a_rig_file_to_a_kalibr_camchain_and_back(tmp_path, data_dir, capsys):
    """A Basalt rig through rig.yaml to Kalibr: every camera and pose kept
    (Kalibr's T_cn_cnm1 of cam1 is its T_cam_rig, the rig frame being cam0's)."""
    source = data_dir / "tumvi_euroc_aprilgrid_frames" / "reference_basalt" / "euroc_ds_calib.json"
    rig_file, camchain = tmp_path / "rig.yaml", tmp_path / "camchain.yaml"
    assert main(["convert", str(source), "--to", "rig", "--out", str(rig_file)]) == 0
    rig = conica.load_rig(rig_file)
    assert rig.names == ["cam0", "cam1"]
    assert main(["convert", str(rig_file), "--to", "kalibr", "--out", str(camchain)]) == 0
    assert "(rig -> kalibr)" in capsys.readouterr().out
    for a, b, pose in zip(basalt.read(source), kalibr.read(camchain), rig.T_cam_rig):
        assert a.camera == b.camera
        np.testing.assert_allclose(a.T_cam_rig, pose, atol=1e-15)
        np.testing.assert_allclose(a.T_cam_rig, b.T_cam_rig, atol=1e-15)
