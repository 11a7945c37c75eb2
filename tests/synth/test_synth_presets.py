"""The lens presets look like the lenses they are named after."""

from __future__ import annotations

import math

import numpy as np
import pytest

import conica
from conica.synth import PRESETS, preset, resolve_lens


def eucm_radius(fu, alpha, beta, theta):
    """Image radius (px) of the ray at ``theta`` from the axis, eq. 11 by hand:
    m = x / (alpha rho + (1 - alpha) z), rho = sqrt(beta x^2 + z^2)."""
    x, z = math.sin(theta), math.cos(theta)
    return fu * x / (alpha * math.sqrt(beta * x * x + z * z) + (1 - alpha) * z)


def test_fisheye185_is_shaped_like_the_papers_lens():
    lens = preset("fisheye185")
    p = lens.camera.params_dict()
    assert lens.camera.model == "eucm" and lens.camera.size == (1296, 966)
    # Table I of the paper, FE185C057HA-1: alpha 0.629 / 0.626, beta 1.02 / 1.03.
    assert abs(p["alpha"] - 0.63) < 0.005 and abs(p["beta"] - 1.02) < 0.011
    assert math.degrees(2 * lens.half_fov) == pytest.approx(185.0)


def test_fisheye185_circle_fits_the_image_height():
    lens = preset("fisheye185")
    p = lens.camera.params_dict()
    w, h = lens.camera.size
    radius_v = eucm_radius(p["fv"], p["alpha"], p["beta"], math.radians(92.5))
    assert p["v0"] - radius_v >= -0.5 and p["v0"] + radius_v <= h - 0.5
    assert radius_v > 0.97 * h / 2  # and fills it, as in the paper's images
    # the ray at the circle's edge projects validly, so the circle is the lens's, not the model's limit
    X = np.array([math.sin(lens.half_fov), 0.0, math.cos(lens.half_fov)])
    assert lens.camera.project(X)[1]


def test_tumvi195_is_a_kannala_brandt_fisheye_at_512():
    lens = preset("tumvi195")
    assert lens.camera.model == "kb4" and lens.camera.size == (512, 512)
    assert math.degrees(2 * lens.half_fov) == pytest.approx(195.0)
    fov = conica.field_of_view(lens.camera)
    assert fov.corners["top_left"] > 97.5  # the image corners lie outside the circle: black, as in TUM-VI


def test_wide120_spans_120_degrees_across():
    fov = conica.field_of_view(preset("wide120").camera)
    assert fov.horizontal_deg == pytest.approx(120.0, abs=1.0)


def test_pinhole_has_mild_radial_distortion():
    lens = preset("pinhole")
    p = lens.camera.params_dict()
    assert lens.camera.model == "pinhole"
    # The image corner's ray, against the distortion-free pinhole: shifted by
    # a few percent of its radius, not more (OpenCV k1, k2 model, eq. 4).
    rays, valid = lens.camera.unproject(np.array([[-0.5, -0.5]]))
    m = rays[0, :2] / rays[0, 2]
    undistorted = np.hypot(m[0] * p["fu"], m[1] * p["fv"])
    distorted = np.hypot(-0.5 - p["u0"], -0.5 - p["v0"])
    assert valid[0] and 0.01 < (undistorted - distorted) / distorted < 0.08


@pytest.mark.parametrize("name", list(PRESETS))
def test_resolve_lens_knows_every_preset(name):
    assert resolve_lens(name).camera == preset(name).camera


def test_a_camera_file_is_a_lens(tmp_path):
    camera = conica.UCM(fu=300, fv=300, u0=320, v0=240, xi=0.8, size=(640, 480))
    path = tmp_path / "cam.yaml"
    conica.save(camera, path)
    lens = resolve_lens(str(path))
    assert lens.camera == camera and lens.half_fov is None
    assert lens.max_angle == pytest.approx(conica.max_ray_angle(camera))


def test_an_unknown_lens_is_refused_with_the_presets_listed():
    with pytest.raises(ValueError, match="fisheye185"):
        resolve_lens("fisheye999")
