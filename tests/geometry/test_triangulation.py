"""Triangulation of ray pairs (midpoint and angular-optimal) and the
reprojection error in each image."""

import numpy as np
import pytest
from _geometry_scenes import R_WIDE, T_WIDE, angle_from_axis, fisheye_185, observe, wide_scene

from conica import geometry

#: Relative accuracy of noise-free points: the rays are exact to about 1e-12 rad.
EXACT = 1e-9


def _cost(X, ra, rb, R, t):
    """Sum over both cameras of sin^2 of the angular error, from the angles directly."""
    ea, eb = geometry.angular_errors(X, ra, rb, R, t)
    return np.sin(ea) ** 2 + np.sin(eb) ** 2


@pytest.mark.parametrize("method", [geometry.triangulate_midpoint, geometry.triangulate_optimal])
def test_exact_without_noise_including_beyond_90_degrees(method):
    scene = wide_scene(seed=1)
    assert (np.degrees(angle_from_axis(scene.X_a)) > 90).any()
    tri = method(scene.rays_a, scene.rays_b, scene.R_b_a, scene.t_b_a)
    assert tri.valid.all()
    err = np.linalg.norm(tri.X_a - scene.X_a, axis=1) / np.linalg.norm(scene.X_a, axis=1)
    assert err.max() < EXACT


def test_optimal_is_never_worse_than_the_midpoint():
    scene = wide_scene(seed=2)
    ra, rb = scene.noisy_rays(1.0, seed=3)
    mid = geometry.triangulate_midpoint(ra, rb, scene.R_b_a, scene.t_b_a)
    opt = geometry.triangulate_optimal(ra, rb, scene.R_b_a, scene.t_b_a)
    c_mid, c_opt = _cost(mid.X_a, ra, rb, scene.R_b_a, scene.t_b_a), _cost(opt.X_a, ra, rb, scene.R_b_a, scene.t_b_a)
    assert (c_opt <= c_mid * (1 + 1e-12)).all()
    assert c_opt.sum() < c_mid.sum()


def test_optimal_beats_the_midpoint_for_points_close_to_one_camera():
    # Points 0.3-0.6 m from camera a, 2 m of baseline: the midpoint splits the gap
    # between the rays in metres, a large angle for camera a; measured ratio 0.14.
    rng = np.random.default_rng(14)
    d = rng.normal(size=(300, 3))
    X = d / np.linalg.norm(d, axis=1, keepdims=True) * rng.uniform(0.3, 0.6, (300, 1))
    scene = observe(fisheye_185(), fisheye_185(), R_WIDE, 5 * T_WIDE, X)
    ra, rb = scene.noisy_rays(1.0, seed=15)
    mid = geometry.triangulate_midpoint(ra, rb, scene.R_b_a, scene.t_b_a)
    opt = geometry.triangulate_optimal(ra, rb, scene.R_b_a, scene.t_b_a)
    optimal = _cost(opt.X_a, ra, rb, scene.R_b_a, scene.t_b_a).sum()
    ratio = optimal / _cost(mid.X_a, ra, rb, scene.R_b_a, scene.t_b_a).sum()
    assert ratio < 0.3


def test_optimal_is_a_stationary_point_of_the_angular_cost():
    # Central differences of the cost computed from the angles (not from the solver's Jacobian).
    scene = wide_scene(seed=4)
    ra, rb = scene.noisy_rays(1.0, seed=5)
    opt = geometry.triangulate_optimal(ra[:20], rb[:20], scene.R_b_a, scene.t_b_a)
    h = 1e-6
    for i in range(20):
        X = opt.X_a[i]
        grad = [(_cost((X + h * e)[None], ra[i:i + 1], rb[i:i + 1], scene.R_b_a, scene.t_b_a)
                 - _cost((X - h * e)[None], ra[i:i + 1], rb[i:i + 1], scene.R_b_a, scene.t_b_a))[0] / (2 * h)
                for e in np.eye(3)]
        slope = _cost(X[None], ra[i:i + 1], rb[i:i + 1], scene.R_b_a, scene.t_b_a)[0] / np.linalg.norm(X)
        assert np.linalg.norm(grad) < 1e-4 * slope + 1e-12


def test_reprojection_errors_are_zero_without_noise():
    scene = wide_scene(seed=6)
    tri = geometry.triangulate_optimal(scene.rays_a, scene.rays_b, scene.R_b_a, scene.t_b_a)
    ea, eb = geometry.reprojection_errors(scene.camera_a, scene.uv_a, scene.camera_b, scene.uv_b, tri.X_a,
                                          scene.R_b_a, scene.t_b_a)
    assert ea.max() < 1e-6 and eb.max() < 1e-6


def test_reprojection_errors_follow_the_pixel_noise():
    # With noise sigma per coordinate and one point fitted to four coordinates, the
    # residual per image is about sigma (a 2-D distance of a partly absorbed error).
    scene = wide_scene(seed=7)
    rng = np.random.default_rng(8)
    sigma = 0.5
    uv_a = scene.uv_a + rng.normal(scale=sigma, size=scene.uv_a.shape)
    uv_b = scene.uv_b + rng.normal(scale=sigma, size=scene.uv_b.shape)
    ra, rb, _ = geometry.lift_pairs(scene.camera_a, uv_a, scene.camera_b, uv_b)
    tri = geometry.triangulate_optimal(ra, rb, scene.R_b_a, scene.t_b_a)
    ea, eb = geometry.reprojection_errors(scene.camera_a, uv_a, scene.camera_b, uv_b, tri.X_a, scene.R_b_a, scene.t_b_a)
    rms = np.sqrt(np.mean(np.concatenate([ea, eb]) ** 2))
    assert 0.3 * sigma < rms < 1.5 * sigma


def test_reprojection_errors_are_measured_in_pixels():
    # A point moved by 1 px worth of angle in camera a shows a 1 px error there.
    scene = wide_scene(seed=9)
    X = scene.X_a[:1]
    uv_shifted = scene.uv_a[:1] + np.array([[1.0, 0.0]])
    ea, eb = geometry.reprojection_errors(scene.camera_a, uv_shifted, scene.camera_b, scene.uv_b[:1], X,
                                          scene.R_b_a, scene.t_b_a)
    np.testing.assert_allclose(ea, 1.0, atol=1e-9)
    assert eb[0] < 1e-6


def test_parallel_rays_and_points_behind_are_invalid():
    scene = wide_scene(seed=10)
    ra, rb = scene.rays_a[:3].copy(), scene.rays_b[:3].copy()
    rb[0] = scene.R_b_a @ ra[0]  # parallel to ray a: a point at infinity
    rb[1] = -rb[1]  # the rays meet behind both cameras
    for method in (geometry.triangulate_midpoint, geometry.triangulate_optimal):
        tri = method(ra, rb, scene.R_b_a, scene.t_b_a)
        np.testing.assert_array_equal(tri.valid, [False, False, True])
        assert np.isnan(tri.X_a[:2]).all() and np.isfinite(tri.X_a[2]).all()


def test_no_valid_point_is_an_error_not_nans():
    scene = wide_scene(seed=11)
    with pytest.raises(ValueError, match="none of the 5"):
        geometry.triangulate_midpoint(scene.rays_a[:5], -scene.rays_b[:5], scene.R_b_a, scene.t_b_a)


def test_zero_baseline():
    scene = wide_scene(seed=12)
    with pytest.raises(ValueError, match="baseline"):
        geometry.triangulate_optimal(scene.rays_a, scene.rays_b, scene.R_b_a, np.zeros(3))


def test_not_a_rotation():
    scene = wide_scene(seed=13)
    with pytest.raises(ValueError, match="R_b_a is not a rotation"):
        geometry.triangulate_midpoint(scene.rays_a, scene.rays_b, 2 * np.eye(3), scene.t_b_a)
