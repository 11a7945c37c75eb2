"""``conica info CAMERA.yaml``: what it prints, checked against the paper's
equations worked out here, and how it fails."""

from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from camera_samples import SAMPLES, samples_of

import conica
from conica.cli import main

FE185 = SAMPLES["eucm-fe185"]  # its image circle is cut by the image: corners outside
PRINTED_DEG = 0.005 + 1e-9  # angles are printed with 2 decimals


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "conica.cli", *args], capture_output=True, text=True, timeout=60)


def _camera_file(tmp_path: Path, sample_id: str) -> Path:
    path = tmp_path / f"{sample_id}.yaml"
    conica.save(SAMPLES[sample_id].camera(), path)
    return path


def _number_after(label: str, text: str) -> float:
    match = re.search(rf"^\s*{re.escape(label)}\s+(-?[0-9.]+(?:e[-+]?\d+)?)", text, re.MULTILINE)
    assert match, f"no line '{label} NUMBER' in:\n{text}"
    return float(match.group(1))


def _eq37_angle_deg(params, u, v):
    """Angle from the axis of the ray through pixel (u, v) by eq. 37, or None
    where eq. 38 fails (outside the image circle)."""
    fu, fv, u0, v0, alpha, beta = params
    mx, my = (u - u0) / fu, (v - v0) / fv
    r2 = mx * mx + my * my
    disc = 1 - (2 * alpha - 1) * beta * r2  # eq. 38
    if disc < 0:
        return None
    z = (1 - alpha * alpha * beta * r2) / (alpha * math.sqrt(disc) + 1 - alpha)
    return math.degrees(math.atan2(math.sqrt(r2), z))


@pytest.fixture(scope="module")
def fe185_info(tmp_path_factory):
    path = _camera_file(tmp_path_factory.mktemp("info"), "eucm-fe185")
    return path, _run("info", str(path))


def test_info_succeeds_quietly(fe185_info):
    _, result = fe185_info
    assert result.returncode == 0 and result.stderr == ""


def test_info_prints_model_and_parameters(fe185_info):
    _, result = fe185_info
    assert re.search(r"^model\s+eucm\b", result.stdout, re.MULTILINE)
    for name, value in FE185.params.items():
        assert _number_after(name, result.stdout) == pytest.approx(value, rel=1e-9)


def test_info_prints_the_largest_ray_angle(fe185_info):
    _, result = fe185_info
    expected = math.degrees(conica.eucm.max_ray_angle(FE185.params["alpha"], FE185.params["beta"]))
    assert _number_after("largest valid ray angle", result.stdout) == pytest.approx(expected, abs=PRINTED_DEG)


def _border_pixels(size):
    # Outer edges of the image: pixel centres at integers, so it spans
    # -0.5 .. w - 0.5; the middle of each side and the four corners.
    w, h = size
    x0, x1, y0, y1, xc, yc = -0.5, w - 0.5, -0.5, h - 0.5, (w - 1) / 2, (h - 1) / 2
    return {"border left": (x0, yc), "border right": (x1, yc), "border top": (xc, y0), "border bottom": (xc, y1),
            "corner top_left": (x0, y0), "corner top_right": (x1, y0),
            "corner bottom_left": (x0, y1), "corner bottom_right": (x1, y1)}


@pytest.mark.parametrize("sample_id", ["eucm-fe185", "eucm-cf5m1414", "eucm-narrow-beta46"])
def test_info_border_and_corner_angles_follow_eq37(tmp_path, sample_id):
    sample = SAMPLES[sample_id]
    result = _run("info", str(_camera_file(tmp_path, sample_id)))
    params = [sample.params[n] for n in conica.EUCM.param_names]
    for place, (u, v) in _border_pixels(sample.size).items():
        expected = _eq37_angle_deg(params, u, v)
        if expected is None:
            assert re.search(rf"^\s*{place}\s+outside the image circle", result.stdout, re.MULTILINE), place
        else:
            assert _number_after(place, result.stdout) == pytest.approx(expected, abs=PRINTED_DEG), place


def test_fe185_has_its_corners_outside_and_sides_inside():
    # The sample is meant to exercise both branches of the border report.
    params = [FE185.params[n] for n in conica.EUCM.param_names]
    angles = {k: _eq37_angle_deg(params, *uv) for k, uv in _border_pixels(FE185.size).items()}
    assert all(angles[k] is None for k in angles if k.startswith("corner"))
    assert all(angles[k] is not None and angles[k] > 90 for k in ("border left", "border right"))


def test_info_prints_conic_type_and_unprojection_radius(fe185_info):
    _, result = fe185_info
    alpha, beta = FE185.params["alpha"], FE185.params["beta"]
    assert re.search(r"conic type\s+ellipse\b", result.stdout)  # alpha > 0.5 (eq. 25)
    radius = 1 / math.sqrt((2 * alpha - 1) * beta)  # eq. 39
    assert _number_after("unprojection radius", result.stdout) == pytest.approx(radius, rel=1e-5)


@pytest.mark.parametrize("sample_id,conic", [("eucm-narrow-beta46", "hyperbola"), ("eucm-alpha0.5", "parabola")])
def test_info_names_the_other_conics(tmp_path, sample_id, conic):
    result = _run("info", str(_camera_file(tmp_path, sample_id)))
    assert re.search(rf"conic type\s+{conic}\b", result.stdout)
    assert re.search(r"unprojection radius\s+unbounded", result.stdout)  # eq. 38 holds for alpha <= 0.5


def test_info_describes_every_model(tmp_path, capsys, model):
    sample_id = next(iter(samples_of(model)))
    path = _camera_file(tmp_path, sample_id)
    assert main(["info", str(path)]) == 0
    out = capsys.readouterr().out
    assert re.search(rf"^model\s+{model}\b", out, re.MULTILINE)
    cam = conica.load(path)
    for name, value in zip(cam.param_names, cam.params):
        assert _number_after(name, out) == pytest.approx(value, rel=1e-9)
    expected = math.degrees(conica.max_ray_angle(cam))
    assert _number_after("largest valid ray angle", out) == pytest.approx(expected, abs=PRINTED_DEG)
    assert ("conic type" in out) == (model == "eucm")


@pytest.mark.parametrize("text,words", [
    (None, "cannot read"),
    ("model: [eucm\n", "YAML"),
    ("model: eucm\nimage_size: [640, 480]\nparams: {fu: 1, fv: 1, u0: 0, v0: 0, alpha: 1.5, beta: 1}\n", "alpha"),
    ("model: pinhole9\nimage_size: [640, 480]\nparams: {}\n", "pinhole9"),
])
def test_info_reports_a_bad_file_on_stderr_only(tmp_path, text, words):
    path = tmp_path / "bad camera.yaml"
    if text is not None:
        path.write_text(text)
    result = _run("info", str(path))
    assert result.returncode != 0
    assert result.stdout == ""
    assert str(path) in result.stderr and words in result.stderr


def test_console_script_runs_info(fe185_info):
    script = Path(sys.executable).with_name("conica")
    if not script.exists():
        pytest.skip(f"no console script beside {sys.executable}")
    path, module_run = fe185_info
    result = subprocess.run([str(script), "info", str(path)], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0 and result.stdout == module_run.stdout


def test_info_numbers_are_not_nan(fe185_info):
    _, result = fe185_info
    assert not re.search(r"\bnan\b", result.stdout, re.IGNORECASE)
    assert np.isfinite(_number_after("largest valid ray angle", result.stdout))
