"""conica.accuracy: the projection error between a true and an estimated camera."""

from __future__ import annotations

import math

import numpy as np
import pytest

import conica
from conica.accuracy import align_rotation, pixel_grid, projection_error

ROUND_TRIP_TOLERANCE_PX = 1e-9  # unproject then project in double precision
W, H = 640, 480


def plain_pinhole(f=500.0, u0=(W - 1) / 2, v0=(H - 1) / 2):
    return conica.Pinhole(fu=f, fv=f, u0=u0, v0=v0, k1=0, k2=0, p1=0, p2=0, k3=0, k4=0, k5=0, k6=0, size=(W, H))


def fisheye(**change):
    p = dict(fu=149.0, fv=148.85, u0=325.0, v0=241.6, alpha=0.63, beta=1.02)
    p.update(change)
    return conica.EUCM(**p, size=(648, 483))


def rotation(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def test_identical_cameras_have_no_error():
    rms, worst = projection_error(fisheye(), fisheye())
    assert rms < ROUND_TRIP_TOLERANCE_PX and worst < ROUND_TRIP_TOLERANCE_PX


def test_a_small_rotation_is_recognised():
    # The same camera turned by R sees ray d at project(R d): aligning finds R
    # and leaves nothing.
    cam = fisheye()
    R_true = rotation([0.3, -0.5, 0.8], math.radians(1.5))
    rays, valid = cam.unproject(pixel_grid(cam, 2000))
    rays = rays[valid & (rays[:, 2] > 0.2)]
    turned, _ = cam.project(rays @ R_true.T)
    R = align_rotation(rays, turned, cam)
    assert np.abs(R - R_true).max() < 1e-10
    moved, _ = cam.project(rays @ R.T)
    assert np.abs(moved - turned).max() < ROUND_TRIP_TOLERANCE_PX


def test_a_one_percent_focal_error_gives_one_percent_of_the_radius():
    # Distortion-free pinhole, principal point at the image centre: a focal
    # length 1 % too long moves every pixel 1 % of its distance r from the
    # centre, and by symmetry no rotation helps. Over a regular grid of the
    # image, max = 0.01 * r(corner pixel) and RMS = 0.01 * sqrt(mean r^2) with
    # mean r^2 = ((W-1)^2 + (H-1)^2) / 12 for a dense grid (a uniform
    # distribution's variance, L^2 / 12, along each axis).
    rms, worst = projection_error(plain_pinhole(), plain_pinhole(f=505.0), n=40000)
    assert worst == pytest.approx(0.01 * math.hypot((W - 1) / 2, (H - 1) / 2), rel=1e-6)
    # the grid's spacing makes its variance (n_u + 1) / (n_u - 1) times L^2 / 12: < 1 % for 230 columns
    assert rms == pytest.approx(0.01 * math.sqrt(((W - 1) ** 2 + (H - 1) ** 2) / 12), rel=0.01)


def test_a_principal_point_shift_is_mostly_absorbed_by_the_rotation():
    true, shifted = fisheye(), fisheye(u0=328.0)
    within = math.radians(80)
    rms_raw, max_raw = projection_error(true, shifted, max_angle=within, align=False)
    assert rms_raw == pytest.approx(3.0) and max_raw == pytest.approx(3.0)  # every pixel moves by (3, 0)
    rms, _ = projection_error(true, shifted, max_angle=within)
    assert rms < 0.5 * rms_raw


def test_max_angle_limits_the_rays_compared():
    # beta changes the projection mostly far from the axis (eq. 11: rho).
    true, other = fisheye(), fisheye(beta=1.06)
    near, _ = projection_error(true, other, max_angle=math.radians(30))
    far, _ = projection_error(true, other)
    assert near < 0.25 * far


def test_rays_the_estimate_cannot_project_count_as_infinitely_far():
    # A pinhole estimate cannot project the true fisheye's rays beyond 90 deg.
    rms, worst = projection_error(fisheye(), plain_pinhole(f=150.0))
    assert math.isinf(rms) and math.isinf(worst)
