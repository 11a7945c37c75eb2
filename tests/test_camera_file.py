"""The YAML camera file: round trip for every model, rejections that name the
file and the field, and atomic saving."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
import yaml

import conica
from conica.camera_file import load_with_extra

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


def _write(tmp_path: Path, text: str, name: str = "camera.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def _eucm_doc() -> dict:
    return yaml.safe_load(EUCM_FILE)


def _expect_rejection(path: Path, field: str, *words: str) -> None:
    with pytest.raises(conica.CameraFileError) as e:
        conica.load(path)
    message = str(e.value)
    assert str(path) in message
    assert e.value.field == field
    if field:
        assert f"'{field}'" in message
    for word in words:
        assert word in message


def test_example_file_loads(tmp_path):
    cam = conica.load(_write(tmp_path, EUCM_FILE))
    assert isinstance(cam, conica.EUCM) and cam.size == (1296, 966)
    assert cam.params.tolist() == [370.0, 370.5, 647.5, 482.5, 0.63, 1.02]


def test_round_trip_is_exact(sample, tmp_path):
    cam = sample.camera()
    path = tmp_path / "cam.yaml"
    conica.save(cam, path)
    back = conica.load(path)
    assert type(back) is type(cam) and back.size == cam.size
    assert np.array_equal(back.params, cam.params)


def test_round_trip_keeps_every_digit(tmp_path):
    awkward = dict(fu=0.1 + 0.2, fv=1 / 3, u0=np.nextafter(640.0, 0.0), v0=2.0 ** -30, alpha=0.7, beta=1e-300)
    cam = conica.EUCM(**awkward, size=(1280, 960))
    conica.save(cam, tmp_path / "cam.yaml")
    assert np.array_equal(conica.load(tmp_path / "cam.yaml").params, cam.params)


def test_extra_blocks_survive_the_round_trip(tmp_path):
    extra = {"stddev": {"fu": 0.02, "alpha": 1e-4}, "calibration": {"images": 138, "lens": "FE185C057HA-1"}}
    cam = conica.load(_write(tmp_path, EUCM_FILE))
    conica.save(cam, tmp_path / "out.yaml", **extra)
    back, back_extra = load_with_extra(tmp_path / "out.yaml")
    assert back == cam and back_extra == extra


def test_extra_blocks_are_read(tmp_path):
    _, extra = load_with_extra(_write(tmp_path, EUCM_FILE + "notes: {by: hand}\n"))
    assert extra == {"notes": {"by": "hand"}}


def test_saved_file_has_the_documented_layout(tmp_path):
    cam = conica.load(_write(tmp_path, EUCM_FILE))
    conica.save(cam, tmp_path / "out.yaml")
    doc = yaml.safe_load((tmp_path / "out.yaml").read_text())
    assert list(doc) == ["model", "image_size", "params"]
    assert doc["model"] == "eucm" and doc["image_size"] == [1296, 966]
    assert list(doc["params"]) == list(conica.EUCM.param_names)


def test_save_refuses_extra_blocks_named_like_the_camera(tmp_path):
    cam = conica.load(_write(tmp_path, EUCM_FILE))
    with pytest.raises(ValueError, match="model"):
        conica.save(cam, tmp_path / "out.yaml", model="ucm")
    assert not (tmp_path / "out.yaml").exists()


def test_save_needs_a_size(tmp_path):
    cam = conica.EUCM(fu=1, fv=1, u0=0, v0=0, alpha=0.5, beta=1)
    with pytest.raises(ValueError, match="size"):
        conica.save(cam, tmp_path / "out.yaml")
    assert list(tmp_path.iterdir()) == []


# --- rejections ----------------------------------------------------------------

def test_rejects_an_unknown_model(tmp_path):
    _expect_rejection(_write(tmp_path, EUCM_FILE.replace("model: eucm", "model: fisheye9")), "model", "fisheye9")


@pytest.mark.parametrize("key", ["model", "image_size", "params"])
def test_rejects_a_missing_block(tmp_path, key):
    doc = _eucm_doc()
    del doc[key]
    _expect_rejection(_write(tmp_path, yaml.safe_dump(doc)), key, "missing")


def test_rejects_a_missing_parameter(tmp_path):
    doc = _eucm_doc()
    del doc["params"]["beta"]
    _expect_rejection(_write(tmp_path, yaml.safe_dump(doc)), "params.beta", "missing")


def test_rejects_an_extra_parameter(tmp_path):
    doc = _eucm_doc()
    doc["params"]["xi"] = 0.9
    _expect_rejection(_write(tmp_path, yaml.safe_dump(doc)), "params.xi")


@pytest.mark.parametrize("value", ["'370'", "abc", "true", "[370]", "null"])
def test_rejects_a_parameter_that_is_not_a_number(tmp_path, value):
    _expect_rejection(_write(tmp_path, EUCM_FILE.replace("fu: 370.0", f"fu: {value}")), "params.fu", "number")


@pytest.mark.parametrize("value", [".nan", ".inf", "-.inf"])
def test_rejects_a_parameter_that_is_not_finite(tmp_path, value):
    _expect_rejection(_write(tmp_path, EUCM_FILE.replace("fv: 370.5", f"fv: {value}")), "params.fv", "finite")


@pytest.mark.parametrize("name,line,value", [
    ("alpha", "alpha: 0.63", "1.5"), ("beta", "beta: 1.02", "-1"), ("beta", "beta: 1.02", "0"),
    ("fu", "fu: 370.0", "0")])
def test_rejects_a_parameter_outside_the_domain(tmp_path, name, line, value):
    _expect_rejection(_write(tmp_path, EUCM_FILE.replace(line, f"{name}: {value}")), f"params.{name}", value)


def test_rejects_parameters_that_are_not_a_mapping(tmp_path):
    doc = _eucm_doc()
    doc["params"] = [370.0, 370.5, 647.5, 482.5, 0.63, 1.02]
    _expect_rejection(_write(tmp_path, yaml.safe_dump(doc)), "params", "mapping")


@pytest.mark.parametrize("size", ["[1296]", "[1296, 966, 3]", "[1296, -966]", "[0, 966]", "[1296.5, 966]",
                                  "'1296x966'", "[true, 966]", "{w: 1296, h: 966}"])
def test_rejects_a_bad_image_size(tmp_path, size):
    _expect_rejection(_write(tmp_path, EUCM_FILE.replace("[1296, 966]", size)), "image_size")


def test_rejects_text_that_is_not_yaml(tmp_path):
    _expect_rejection(_write(tmp_path, "model: [eucm\nimage_size: {\n"), "", "YAML")


@pytest.mark.parametrize("text", ["- eucm\n- [1296, 966]\n", "just a sentence\n", ""])
def test_rejects_a_document_that_is_not_a_mapping(tmp_path, text):
    _expect_rejection(_write(tmp_path, text), "", "mapping")


def test_rejects_a_missing_file(tmp_path):
    _expect_rejection(tmp_path / "no_such_camera.yaml", "", "cannot read")


def test_rejects_a_folder(tmp_path):
    _expect_rejection(tmp_path, "", "cannot read")


# --- atomic saving ---------------------------------------------------------------

def test_save_leaves_no_temporary_files(tmp_path):
    conica.save(conica.load(_write(tmp_path, EUCM_FILE)), tmp_path / "out.yaml")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["camera.yaml", "out.yaml"]


def test_save_replaces_an_existing_file_whole(tmp_path):
    cam = conica.load(_write(tmp_path, EUCM_FILE))
    fresh = tmp_path / "fresh.yaml"
    conica.save(cam, fresh)
    existing = _write(tmp_path, "# an older, longer file\n" * 2000, "existing.yaml")
    conica.save(cam, existing)
    assert existing.read_text() == fresh.read_text()
    assert conica.load(existing) == cam


def test_failed_save_keeps_the_old_file(tmp_path, monkeypatch):
    old = _write(tmp_path, EUCM_FILE, "existing.yaml")
    cam = conica.UCM(fu=300, fv=300, u0=320, v0=240, xi=0.9, size=(640, 480))

    def fail(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(OSError, match="disk full"):
        conica.save(cam, old)
    monkeypatch.undo()
    assert old.read_text() == EUCM_FILE
    assert [p.name for p in tmp_path.iterdir()] == ["existing.yaml"]


def test_save_gives_a_new_file_the_mode_a_plain_open_would(tmp_path):
    # mkstemp alone would leave the camera file readable by its owner only (0600).
    plain = tmp_path / "plain.txt"
    plain.write_text("x")
    path = tmp_path / "camera.yaml"
    conica.save(conica.EUCM(fu=300, fv=300, u0=320, v0=240, alpha=0.6, beta=1.0, size=(640, 480)), path)
    assert path.stat().st_mode & 0o777 == plain.stat().st_mode & 0o777


def test_save_keeps_the_mode_of_the_file_it_replaces(tmp_path):
    path = tmp_path / "camera.yaml"
    path.write_text("old")
    os.chmod(path, 0o640)
    conica.save(conica.EUCM(fu=300, fv=300, u0=320, v0=240, alpha=0.6, beta=1.0, size=(640, 480)), path)
    assert path.stat().st_mode & 0o777 == 0o640
