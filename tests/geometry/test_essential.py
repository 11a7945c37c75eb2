"""Essential matrix and relative pose on bearing vectors."""

import numpy as np
import pytest
from _geometry_scenes import (
    angle_from_axis,
    fisheye_185,
    floor_scene,
    narrow_pinhole,
    observe,
    rotation,
    rotation_angle,
    wide_scene,
)

from conica import geometry

#: Noise-free rays come from project / unproject round trips (about 1e-12 rad).
EXACT = 1e-9


def _same_up_to_scale(E1, E2):
    E1, E2 = E1 / np.linalg.norm(E1), E2 / np.linalg.norm(E2)
    return min(np.abs(E1 - E2).max(), np.abs(E1 + E2).max())


def test_scene_has_points_beyond_90_degrees_in_both_cameras():
    scene = wide_scene(seed=1)
    X_b = scene.X_a @ scene.R_b_a.T + scene.t_b_a
    assert (np.degrees(angle_from_axis(scene.X_a)) > 90).sum() > 30
    assert (np.degrees(angle_from_axis(X_b)) > 90).sum() > 20


def test_eight_point_recovers_t_cross_R():
    scene = wide_scene(seed=1)
    est = geometry.estimate_essential(scene.rays_a, scene.rays_b)
    truth = geometry.essential_from_pose(scene.R_b_a, scene.t_b_a)
    assert _same_up_to_scale(est.E_b_a, truth) < EXACT
    np.testing.assert_allclose(np.linalg.svd(est.E_b_a, compute_uv=False), [1, 1, 0], atol=1e-12)


def test_essential_from_pose_is_t_cross_R():
    # Worked by hand: t = (1, 0, 0), R = I gives [t]x = [[0,0,0],[0,0,-1],[0,1,0]].
    E = geometry.essential_from_pose(np.eye(3), [1.0, 0.0, 0.0])
    np.testing.assert_array_equal(E, [[0, 0, 0], [0, 0, -1], [0, 1, 0]])


def test_eight_points_suffice():
    scene = wide_scene(seed=2)
    pick = np.argsort(angle_from_axis(scene.X_a))[np.linspace(0, len(scene.X_a) - 1, 8).astype(int)]
    est = geometry.estimate_essential(scene.rays_a[pick], scene.rays_b[pick])
    assert _same_up_to_scale(est.E_b_a, geometry.essential_from_pose(scene.R_b_a, scene.t_b_a)) < EXACT


def test_relative_pose_is_exact_without_noise():
    scene = wide_scene(seed=3)
    pose = geometry.relative_pose(scene.rays_a, scene.rays_b)
    np.testing.assert_allclose(pose.R_b_a, scene.R_b_a, atol=EXACT)
    np.testing.assert_allclose(pose.t_b_a, scene.t_b_a / np.linalg.norm(scene.t_b_a), atol=EXACT)
    assert pose.inliers.all()


def test_cheirality_on_rays_when_every_point_is_behind_the_image_plane():
    # All points at 95-120 deg from both optical axes (z < 0 in both cameras): a
    # cheirality test on z would reject the true pose; one along the rays keeps it.
    rng = np.random.default_rng(4)
    theta = np.radians(rng.uniform(95, 120, 400))
    phi = rng.uniform(0, 2 * np.pi, 400)
    directions = np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)], 1)
    X = directions * rng.uniform(3, 6, (400, 1))
    R, t = rotation([0.0, 0.0, 0.3]), np.array([0.0, 0.0, -0.4])  # a roll and a step back along the axis
    scene = observe(fisheye_185(), fisheye_185(), R, t, X)
    X_b = scene.X_a @ R.T + t
    assert len(scene.X_a) > 50 and (scene.X_a[:, 2] < 0).all() and (X_b[:, 2] < 0).all()
    pose = geometry.relative_pose(scene.rays_a, scene.rays_b)
    np.testing.assert_allclose(pose.R_b_a, R, atol=EXACT)
    np.testing.assert_allclose(pose.t_b_a, t / np.linalg.norm(t), atol=EXACT)


def test_matches_opencv_recover_pose_for_a_pinhole_pair():
    # Independent golden: OpenCV's findEssentialMat + recoverPose on normalised points (all z > 0).
    import cv2

    cam = narrow_pinhole()
    rng = np.random.default_rng(5)
    X = np.stack([rng.uniform(-1.5, 1.5, 60), rng.uniform(-1, 1, 60), rng.uniform(3, 6, 60)], axis=1)
    scene = observe(cam, cam, rotation([0.03, -0.08, 0.02]), np.array([0.4, 0.05, -0.1]), X)
    a, b = scene.rays_a, scene.rays_b
    pa, pb = a[:, :2] / a[:, 2:], b[:, :2] / b[:, 2:]
    E_cv, _ = cv2.findEssentialMat(pa, pb, np.eye(3), method=cv2.LMEDS)
    _, R_cv, t_cv, _ = cv2.recoverPose(E_cv, pa, pb, np.eye(3))
    pose = geometry.relative_pose(a, b)
    np.testing.assert_allclose(pose.R_b_a, R_cv, atol=1e-6)
    np.testing.assert_allclose(pose.t_b_a, t_cv.ravel(), atol=1e-6)


#: Errors per pixel of noise: measured 0.037 deg (rotation) and 0.39 deg (direction of
#: travel) for this scene; the bounds leave a factor of about 2.5 for other seeds.
ROTATION_DEG_PER_PX = 0.1
DIRECTION_DEG_PER_PX = 1.0


@pytest.mark.parametrize("sigma", [0.1, 0.5, 1.0])
def test_degrades_gracefully_with_pixel_noise(sigma):
    scene = wide_scene(seed=6)
    ra, rb = scene.noisy_rays(sigma, seed=7)
    pose = geometry.relative_pose(ra, rb)
    t_true = scene.t_b_a / np.linalg.norm(scene.t_b_a)
    assert np.degrees(rotation_angle(pose.R_b_a, scene.R_b_a)) < ROTATION_DEG_PER_PX * sigma
    assert np.degrees(np.arccos(np.clip(pose.t_b_a @ t_true, -1, 1))) < DIRECTION_DEG_PER_PX * sigma


def test_ransac_rejects_wrong_matches():
    scene = wide_scene(seed=8)
    ra, rb = scene.noisy_rays(0.3, seed=9)
    rng = np.random.default_rng(10)
    bad = rng.random(len(ra)) < 0.3
    rb = rb.copy()
    rb[bad] = rb[rng.permutation(np.flatnonzero(bad))]
    moved = bad & (np.linalg.norm(rb - scene.rays_b, axis=1) > 0.05)
    pose = geometry.relative_pose(ra, rb, ransac_threshold=np.radians(0.3), rng=11)
    assert not (pose.inliers & moved).any()
    assert pose.inliers[~bad].mean() > 0.9
    assert np.degrees(rotation_angle(pose.R_b_a, scene.R_b_a)) < 0.1


def test_errors_are_angles_to_the_epipolar_plane():
    # A ray of b tilted by a known angle out of the epipolar plane has that error.
    scene = wide_scene(seed=12)
    E = geometry.essential_from_pose(scene.R_b_a, scene.t_b_a)
    a, b = scene.rays_a[:1], scene.rays_b[:1]
    normal = E @ a[0]
    normal /= np.linalg.norm(normal)
    tilted = np.cos(0.01) * b[0] + np.sin(0.01) * normal
    errors = geometry.essential_errors(E, a, tilted[None])
    assert errors[0] >= 0.01 - 1e-12
    assert errors[0] < 0.011


def test_seven_correspondences_are_too_few():
    scene = wide_scene(seed=13)
    with pytest.raises(ValueError, match="at least 8"):
        geometry.estimate_essential(scene.rays_a[:7], scene.rays_b[:7])


def test_planar_scene_is_degenerate_for_the_eight_point_algorithm():
    scene = floor_scene(seed=14)
    with pytest.raises(ValueError, match="planar scene"):
        geometry.estimate_essential(scene.rays_a, scene.rays_b)


def test_pure_rotation_is_degenerate():
    scene = wide_scene(seed=15)
    with pytest.raises(ValueError, match="no translation"):
        geometry.relative_pose(scene.rays_a, scene.rays_a @ scene.R_b_a.T)


def test_all_identical_rays():
    ray = np.tile([[0.0, 0.0, 1.0]], (20, 1))
    with pytest.raises(ValueError, match="identical"):
        geometry.estimate_essential(ray, ray)


def test_mismatched_lengths():
    scene = wide_scene(seed=16)
    with pytest.raises(ValueError, match="pairs"):
        geometry.estimate_essential(scene.rays_a[:20], scene.rays_b[:19])


def test_zero_ray_is_rejected():
    scene = wide_scene(seed=17)
    ra = scene.rays_a.copy()
    ra[3] = 0.0
    with pytest.raises(ValueError, match="zero vector"):
        geometry.estimate_essential(ra, scene.rays_b)
