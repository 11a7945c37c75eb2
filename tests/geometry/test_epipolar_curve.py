"""The epipolar curve of a pixel in the other fisheye image."""

import numpy as np
import pytest
from _geometry_scenes import fisheye_185, wide_scene

import conica
from conica import geometry

#: A conic fitted to exact points of a conic leaves singular values at rounding level.
CONIC_RESIDUAL = 1e-9


def _conic_residual(uv):
    """Smallest singular value over the largest of the design matrix of the
    general conic a u^2 + b uv + c v^2 + d u + e v + f = 0 (coordinates scaled
    to about 1): 0 exactly when all points lie on one conic."""
    p = (uv - uv.mean(0)) / np.abs(uv - uv.mean(0)).max()
    u, v = p[:, 0], p[:, 1]
    D = np.stack([u * u, u * v, v * v, u, v, np.ones_like(u)], axis=1)
    s = np.linalg.svd(D, compute_uv=False)
    return s[-1] / s[0]


def test_the_true_match_lies_on_the_curve():
    scene = wide_scene(seed=1)
    for i in range(0, len(scene.X_a), 25):
        uv, valid = geometry.epipolar_curve(scene.camera_a, scene.uv_a[i], scene.camera_b, scene.R_b_a, scene.t_b_a,
                                            samples=20000)
        gap = np.linalg.norm(uv[valid] - scene.uv_b[i], axis=1).min()
        assert gap < 0.05, f"point {i}: {gap} px from the curve"


def test_curve_samples_satisfy_the_epipolar_constraint():
    scene = wide_scene(seed=2)
    E = geometry.essential_from_pose(scene.R_b_a, scene.t_b_a)
    uv, valid = geometry.epipolar_curve(scene.camera_a, scene.uv_a[0], scene.camera_b, scene.R_b_a, scene.t_b_a)
    rays_b, ok = scene.camera_b.unproject(uv[valid])
    assert ok.all() and valid.sum() > 100
    np.testing.assert_allclose(rays_b @ (E @ scene.rays_a[0]), 0.0, atol=1e-9)


def test_under_eucm_the_epipolar_curve_is_a_conic():
    # The paper: under EUCM the image of a plane through the centre (here the
    # epipolar plane) is a conic. Checked by a general conic fit to the samples.
    scene = wide_scene(seed=3)
    uv, valid = geometry.epipolar_curve(scene.camera_a, scene.uv_a[5], scene.camera_b, scene.R_b_a, scene.t_b_a,
                                        samples=400, full=True)
    assert valid.sum() > 100
    assert _conic_residual(uv[valid]) < CONIC_RESIDUAL


def test_under_kannala_brandt_it_is_not_a_conic():
    # The same check on an equidistant lens fails: the test can tell a conic from another curve.
    kb = conica.KannalaBrandt4(fu=330.0, fv=330.0, u0=648.0, v0=483.0, k1=0.0, k2=0.0, k3=0.0, k4=0.0, size=(1296, 966))
    scene = wide_scene(seed=3)
    uv_a, _ = kb.project(scene.X_a[5])
    uv, valid = geometry.epipolar_curve(kb, uv_a, kb, scene.R_b_a, scene.t_b_a, samples=400, full=True)
    assert _conic_residual(uv[valid]) > 1e3 * CONIC_RESIDUAL


def test_curve_runs_from_the_epipole_to_the_vanishing_point():
    scene = wide_scene(seed=4)
    cam = scene.camera_b
    uv, valid = geometry.epipolar_curve(scene.camera_a, scene.uv_a[0], cam, scene.R_b_a, scene.t_b_a)
    epipole, _ = cam.project(scene.t_b_a)
    vanishing, _ = cam.project(scene.R_b_a @ scene.rays_a[0])
    np.testing.assert_allclose(uv[0], epipole, atol=1e-9)
    np.testing.assert_allclose(uv[-1], vanishing, atol=1e-9)


def test_pixel_without_a_ray():
    scene = wide_scene(seed=5)
    with pytest.raises(ValueError, match="has no ray"):
        geometry.epipolar_curve(scene.camera_a, [0.0, 0.0], scene.camera_b, scene.R_b_a, scene.t_b_a)


def test_ray_along_the_baseline():
    cam = fisheye_185()
    t = np.array([0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="baseline"):
        geometry.epipolar_curve(cam, [648.0, 483.0], cam, np.eye(3), t)


def test_zero_baseline():
    cam = fisheye_185()
    with pytest.raises(ValueError, match="baseline"):
        geometry.epipolar_curve(cam, [600.0, 483.0], cam, np.eye(3), np.zeros(3))
