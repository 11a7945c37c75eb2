"""The virtual cameras (views) and the rotation convention of docs/geometry.md."""

import math

import numpy as np
import pytest

from conica.rectify import CylindricalView, EquirectView, PinholeView, make_view


def R(yaw=0.0, pitch=0.0, roll=0.0):
    return PinholeView(size=(10, 10), fov_deg=90, yaw_deg=yaw, pitch_deg=pitch, roll_deg=roll).R_source_from_virtual


# Expected columns below are worked by hand from Ry(yaw) Rx(pitch) Rz(roll)
# in the camera frame x right, y down, z forward.

def test_positive_yaw_looks_right():
    np.testing.assert_allclose(R(yaw=90) @ [0, 0, 1], [1, 0, 0], atol=1e-15)


def test_positive_pitch_looks_up():
    np.testing.assert_allclose(R(pitch=90) @ [0, 0, 1], [0, -1, 0], atol=1e-15)


def test_positive_roll_turns_the_view_x_axis_toward_y():
    np.testing.assert_allclose(R(roll=90) @ [1, 0, 0], [0, 1, 0], atol=1e-15)


def test_yaw_is_applied_before_pitch():
    # Ry(90) Rx(90): the axis goes up (pitch about the yawed x axis), the view's x axis points backwards.
    r = R(yaw=90, pitch=90)
    np.testing.assert_allclose(r @ [0, 0, 1], [0, -1, 0], atol=1e-15)
    np.testing.assert_allclose(r @ [1, 0, 0], [0, 0, -1], atol=1e-15)


def test_rotation_is_orthonormal():
    r = R(yaw=33, pitch=-21, roll=12)
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-15)
    assert np.linalg.det(r) == pytest.approx(1.0)


def test_pinhole_focal_from_the_field_of_view():
    # Half the width over tan(half the field of view): 640 px, 90 deg -> 320 px.
    view = PinholeView(size=(640, 480), fov_deg=90)
    assert view.fx == pytest.approx(320.0) and view.fy == pytest.approx(320.0)
    assert (view.cx, view.cy) == (319.5, 239.5)
    np.testing.assert_allclose(view.K, [[320, 0, 319.5], [0, 320, 239.5], [0, 0, 1]])


@pytest.mark.parametrize("view", [
    PinholeView(size=(640, 480), fov_deg=100),
    CylindricalView(size=(640, 480), fov_deg=240),
    EquirectView(size=(640, 320), fov_deg=300),
], ids=["pinhole", "cylindrical", "equirect"])
def test_rays_and_project_are_inverse(view):
    w, h = view.size
    u, v = np.meshgrid(np.linspace(0, w - 1, 17), np.linspace(0, h - 1, 13))
    uv = np.stack([u, v], axis=-1)
    rays, ok = view.rays(uv)
    back, ok2 = view.project(rays)
    assert ok.all() and ok2.all()
    np.testing.assert_allclose(back, uv, atol=1e-9)


def test_pinhole_view_cannot_show_directions_behind_it():
    uv, ok = PinholeView(size=(64, 48), fov_deg=90).project(np.array([[0.0, 0.0, -1.0], [1.0, 0.0, 0.0]]))
    assert not ok.any() and np.isnan(uv).all()


def test_cylindrical_view_keeps_vertical_lines_vertical():
    # A vertical 3-D line (x, z fixed, y varying) has one azimuth: one column.
    view = CylindricalView(size=(640, 480), fov_deg=180)
    line = np.stack([np.full(9, 1.5), np.linspace(-2, 2, 9), np.full(9, 0.7)], axis=1)
    uv, ok = view.project(line)
    assert ok.all()
    np.testing.assert_allclose(uv[:, 0], uv[0, 0], atol=1e-12)
    assert uv[0, 0] == pytest.approx(view.cx + view.fx * math.atan2(1.5, 0.7))


def test_equirect_view_shows_directions_behind_the_camera():
    view = EquirectView(size=(720, 360), fov_deg=360)
    uv, ok = view.project(np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]))
    assert ok.all()
    # lon = pi at the right edge (fx = 720 / 2 pi), the downward pole at lat = +pi / 2.
    assert uv[0, 0] == pytest.approx(359.5 + 720 / (2 * math.pi) * math.pi)
    assert uv[1, 1] == pytest.approx(179.5 + 720 / (2 * math.pi) * math.pi / 2)


def test_equirect_rows_beyond_the_poles_have_no_ray():
    view = EquirectView(size=(100, 100), fov_deg=90)  # 90 deg over 100 px: rows beyond +-90 deg of latitude exist
    quarter = view.fy * math.pi / 2
    rays, ok = view.rays(np.array([[50.0, 49.5 + 0.99 * quarter], [50.0, 49.5 + 1.01 * quarter]]))
    np.testing.assert_array_equal(ok, [True, False])


def test_pinhole_view_rejects_180_degrees():
    with pytest.raises(ValueError, match="CylindricalView or EquirectView"):
        PinholeView(size=(64, 48), fov_deg=180)


def test_fov_and_focal_are_exclusive():
    with pytest.raises(ValueError, match="exactly one"):
        PinholeView(size=(64, 48), fov_deg=90, focal=100)
    with pytest.raises(ValueError, match="exactly one"):
        CylindricalView(size=(64, 48))


def test_views_are_immutable():
    view = PinholeView(size=(64, 48), fov_deg=90)
    with pytest.raises(AttributeError, match="immutable"):
        view.yaw_deg = 10.0
    with pytest.raises(ValueError, match="read-only"):
        view.R_source_from_virtual[0, 0] = 2.0


def test_bad_angles_and_field_of_view():
    with pytest.raises(ValueError, match="finite"):
        PinholeView(size=(64, 48), fov_deg=90, yaw_deg=float("nan"))
    with pytest.raises(ValueError, match="fov_deg must be a finite number > 0"):
        CylindricalView(size=(64, 48), fov_deg=-10)


def test_bad_size():
    with pytest.raises(ValueError, match="size"):
        EquirectView(size=(0, 48), fov_deg=90)


def test_make_view_defaults_and_unknown_kind():
    assert make_view("pinhole", (640, 480)).fx == pytest.approx(320.0)  # 90 deg
    assert make_view("equirect", (640, 480)).fx == pytest.approx(640 / math.pi)  # 180 deg
    with pytest.raises(ValueError, match="unknown view 'fisheye'"):
        make_view("fisheye", (640, 480))
