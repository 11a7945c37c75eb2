"""Homography between two calibrated cameras (paper eq. 40-47), on rays."""

import numpy as np
import pytest
from _geometry_scenes import (
    FLOOR_DISTANCE,
    FLOOR_NORMAL,
    angle_from_axis,
    fisheye_185,
    floor_scene,
    narrow_pinhole,
    observe,
    rotation,
    rotation_angle,
    true_homography,
)

from conica import geometry

#: Noise-free data: the rays come from project / unproject round trips
#: (about 1e-12 rad), so H, R, t/d and n agree to far better than this.
EXACT = 1e-9


def test_scene_has_points_beyond_90_degrees():
    scene = floor_scene(seed=1)
    assert len(scene.X_a) > 100
    assert np.degrees(angle_from_axis(scene.X_a)).max() > 110


def test_dlt_recovers_the_homography_of_eq_46_exactly():
    scene = floor_scene(seed=1)
    est = geometry.estimate_homography(scene.rays_a, scene.rays_b)
    np.testing.assert_allclose(est.H_b_a, true_homography(scene), atol=EXACT)
    assert est.inliers.all()


def test_four_points_suffice():
    scene = floor_scene(seed=2)
    pick = np.argsort(angle_from_axis(scene.X_a))[[0, 60, 120, -1]]  # spread over the field, one beyond 110 deg
    est = geometry.estimate_homography(scene.rays_a[pick], scene.rays_b[pick])
    np.testing.assert_allclose(est.H_b_a, true_homography(scene), atol=EXACT)


def test_surface_points_of_eq_42_give_the_same_homography():
    scene = floor_scene(seed=3)
    Xp_a, _ = geometry.lift_to_surface(scene.camera_a, scene.uv_a)
    Xp_b, _ = geometry.lift_to_surface(scene.camera_b, scene.uv_b)
    est = geometry.estimate_homography(Xp_a, Xp_b)
    np.testing.assert_allclose(est.H_b_a, true_homography(scene), atol=EXACT)


def test_surface_points_are_eq_42():
    # Eq. 42: X_p = (x_m, y_m, z) with m = K^-1 p; z from eq. 37 worked by hand here.
    cam = fisheye_185()
    fu, fv, u0, v0, alpha, beta = cam.params
    uv = np.array([[100.0, 200.0], [648.0, 483.0], [1100.0, 800.0]])
    Xp, valid = geometry.lift_to_surface(cam, uv)
    mx, my = (uv[:, 0] - u0) / fu, (uv[:, 1] - v0) / fv
    r2 = mx ** 2 + my ** 2
    z = (1 - alpha ** 2 * beta * r2) / (alpha * np.sqrt(1 - (2 * alpha - 1) * beta * r2) + 1 - alpha)
    assert valid.all()
    np.testing.assert_allclose(Xp, np.stack([mx, my, z], axis=1), atol=1e-12)


def test_lift_to_surface_is_only_for_eucm():
    with pytest.raises(ValueError, match="EUCM"):
        geometry.lift_to_surface(narrow_pinhole(), np.zeros((1, 2)))


def test_matches_opencv_find_homography_for_a_pinhole_pair():
    # Independent golden: OpenCV's DLT on pinhole-normalised points (valid here, all z > 0).
    import cv2

    cam = narrow_pinhole()
    rng = np.random.default_rng(4)
    X = np.stack([rng.uniform(-1, 1, 40), rng.uniform(-0.8, 0.8, 40), np.full(40, 3.0)], axis=1)
    scene = observe(cam, cam, rotation([0.02, -0.05, 0.01]), np.array([0.2, 0.05, -0.1]), X)
    a, b = scene.rays_a, scene.rays_b
    H_cv, _ = cv2.findHomography(a[:, :2] / a[:, 2:], b[:, :2] / b[:, 2:], 0)
    H = geometry.estimate_homography(a, b).H_b_a
    H_cv = H_cv / np.linalg.svd(H_cv, compute_uv=False)[1] * np.sign(H_cv[2, 2] * H[2, 2])
    np.testing.assert_allclose(H, H_cv, atol=1e-8)


def test_decomposition_contains_the_true_motion_and_plane():
    scene = floor_scene(seed=5)
    est = geometry.estimate_homography(scene.rays_a, scene.rays_b)
    solutions = geometry.decompose_homography(est.H_b_a, scene.rays_a, scene.rays_b)
    assert 1 <= len(solutions) <= 2
    errors = [max(np.abs(s.R_b_a - scene.R_b_a).max(), np.abs(s.t_over_d - scene.t_b_a / FLOOR_DISTANCE).max(),
                  np.abs(s.normal_a - FLOOR_NORMAL).max()) for s in solutions]
    assert min(errors) < EXACT
    assert all(s.points_in_front == len(scene.X_a) for s in solutions)


def test_decomposition_rejects_solutions_with_the_plane_behind():
    # Of the four algebraic solutions, the sign-flipped pairs put the plane behind camera a.
    scene = floor_scene(seed=5)
    H = true_homography(scene)
    for s in geometry.decompose_homography(H, scene.rays_a, scene.rays_b):
        assert (scene.rays_a @ s.normal_a > 0).all()
        assert (scene.rays_b @ (s.R_b_a @ s.normal_a) > 0).all()


def test_pure_rotation_has_no_plane():
    scene = floor_scene(seed=6)
    rays_b = scene.rays_a @ scene.R_b_a.T
    H = geometry.estimate_homography(scene.rays_a, rays_b).H_b_a
    (s,) = geometry.decompose_homography(H, scene.rays_a, rays_b)
    np.testing.assert_allclose(s.R_b_a, scene.R_b_a, atol=EXACT)
    np.testing.assert_allclose(s.t_over_d, 0.0)
    assert s.normal_a is None


@pytest.mark.parametrize("sigma", [0.1, 0.5, 1.0])
def test_degrades_gracefully_with_pixel_noise(sigma):
    # Errors grow linearly with the noise (measured 0.06, 0.26 deg and 0.003 per px for
    # this scene); the bounds leave a factor of about 2.5 for other seeds.
    scene = floor_scene(seed=7)
    ra, rb = scene.noisy_rays(sigma, seed=8)
    H = geometry.estimate_homography(ra, rb).H_b_a
    solutions = geometry.decompose_homography(H, ra, rb)
    best = min(solutions, key=lambda s: rotation_angle(s.R_b_a, scene.R_b_a))
    assert np.degrees(rotation_angle(best.R_b_a, scene.R_b_a)) < 0.15 * sigma
    assert np.degrees(np.arccos(best.normal_a @ FLOOR_NORMAL)) < 0.6 * sigma
    assert np.linalg.norm(best.t_over_d - scene.t_b_a / FLOOR_DISTANCE) < 0.008 * sigma


def test_ransac_finds_the_inliers_among_outliers():
    scene = floor_scene(seed=9)
    ra, rb = scene.noisy_rays(0.3, seed=10)
    rng = np.random.default_rng(11)
    bad = rng.random(len(ra)) < 0.3
    rb = rb.copy()
    rb[bad] = rb[rng.permutation(np.flatnonzero(bad))]  # wrong partners
    moved = bad & (np.linalg.norm(rb - scene.rays_b, axis=1) > 0.05)
    est = geometry.estimate_homography(ra, rb, ransac_threshold=np.radians(0.5), rng=12)
    assert not (est.inliers & moved).any()
    assert est.inliers[~bad].mean() > 0.95
    np.testing.assert_allclose(est.H_b_a, true_homography(scene), atol=5e-3)


def test_ransac_is_reproducible_with_a_seed():
    scene = floor_scene(seed=13)
    ra, rb = scene.noisy_rays(0.5, seed=14)
    rb[:40] = rb[::-1][:40]
    e1 = geometry.estimate_homography(ra, rb, ransac_threshold=np.radians(0.5), rng=15)
    e2 = geometry.estimate_homography(ra, rb, ransac_threshold=np.radians(0.5), rng=15)
    np.testing.assert_array_equal(e1.H_b_a, e2.H_b_a)


def test_a_ray_mapped_backwards_is_an_outlier():
    scene = floor_scene(seed=16)
    H = true_homography(scene)
    errors = geometry.homography_errors(H, scene.rays_a, -scene.rays_b)
    np.testing.assert_allclose(errors, np.pi, atol=1e-9)


def test_too_few_correspondences():
    scene = floor_scene(seed=17)
    with pytest.raises(ValueError, match="at least 4"):
        geometry.estimate_homography(scene.rays_a[:3], scene.rays_b[:3])


def test_collinear_points():
    scene = floor_scene(seed=18)
    line = np.stack([np.linspace(-2, 2, 10), np.full(10, FLOOR_DISTANCE), np.full(10, 3.0)], axis=1)
    rays_b = line @ scene.R_b_a.T + scene.t_b_a
    with pytest.raises(ValueError, match="collinear"):
        geometry.estimate_homography(line, rays_b)


def test_three_of_four_collinear():
    X = np.array([[-1.0, 1.2, 3.0], [0.0, 1.2, 3.0], [1.0, 1.2, 3.0], [0.0, 1.2, 5.0]])
    Xb = X @ floor_scene(seed=19).R_b_a.T + np.array([0.3, 0.0, 0.1])
    with pytest.raises(ValueError, match="collinear"):
        geometry.estimate_homography(X, Xb)


def test_all_identical_points():
    ray = np.tile([[0.1, 0.2, 1.0]], (10, 1))
    with pytest.raises(ValueError, match="identical"):
        geometry.estimate_homography(ray, ray)


def test_non_finite_rays_are_rejected_by_name():
    scene = floor_scene(seed=20)
    ra = scene.rays_a.copy()
    ra[5] = np.nan
    with pytest.raises(ValueError, match="rays_a.*not finite"):
        geometry.estimate_homography(ra, scene.rays_b)


def test_all_pixels_without_rays():
    cam = fisheye_185()
    outside = np.array([[0.0, 0.0], [1295.0, 965.0], [1295.0, 0.0], [0.0, 965.0]])  # corners beyond eq. 39
    assert not cam.unproject(outside)[1].any()
    with pytest.raises(ValueError, match="none of the 4"):
        geometry.lift_pairs(cam, outside, cam, outside)


def test_decompose_rejects_a_singular_matrix():
    scene = floor_scene(seed=22)
    with pytest.raises(ValueError, match="singular"):
        geometry.decompose_homography(np.diag([1.0, 1.0, 0.0]), scene.rays_a, scene.rays_b)


def test_lift_pairs_keeps_pairs_valid_in_both():
    cam = fisheye_185()
    uv = np.array([[648.0, 483.0], [0.0, 0.0], [700.0, 500.0]])
    ra, rb, valid = geometry.lift_pairs(cam, uv, cam, uv[::-1])
    np.testing.assert_array_equal(valid, [True, False, True])
    assert len(ra) == valid.sum() == len(rb)


def test_three_collinear_in_one_view_only():
    # No plane maps four points in general position onto three collinear ones: H would be singular.
    a = np.array([[-1.0, -1.0, 3.0], [1.0, -1.0, 3.0], [1.0, 1.0, 3.0], [-1.0, 1.0, 3.0]])
    b = np.array([[-1.0, 0.0, 3.0], [0.0, 0.0, 3.0], [1.0, 0.0, 3.0], [0.0, 1.0, 3.0]])
    with pytest.raises(ValueError, match="singular homography"):
        geometry.estimate_homography(a, b)
