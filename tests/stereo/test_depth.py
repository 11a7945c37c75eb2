"""Dense depth (issue 12 part 4): the range formula against the textbook
ones, a rendered plane against its true range, and a jy pair against the
triangulated board corners."""

import cv2
import numpy as np
import pytest
from plane_scene import render, texture, true_range
from test_rectification import R_RIGHT_LEFT, T_RIGHT_LEFT, scene, synthetic_rig

from conica.geometry.triangulation import reprojection_errors, triangulate_optimal
from conica.stereo import SgbmSettings, depth_from_pair, range_from_disparity, rectify_pair
from conica.transforms import pose_rotation

#: the issue's bounds: the board's square from triangulation, and dense against sparse (median, of the range)
SQUARE_TOLERANCE = 0.005
DENSE_TOLERANCE = 0.01


def exact_disparities(pair, X):
    """Each point's pixel in both views of the pair, from the points themselves."""
    in_rect = X @ pair.R_left_rect  # left rectified frame
    uv_l, ok_l = pair.views[0].project(in_rect)
    uv_r, ok_r = pair.views[1].project(in_rect - [pair.baseline, 0.0, 0.0])
    ok = ok_l & ok_r
    return uv_l[ok], uv_l[ok, 0] - uv_r[ok, 0], in_rect[ok]


def test_pinhole_range_is_the_textbook_depth_along_the_ray():
    pair = rectify_pair(synthetic_rig(), kind="pinhole", maps=False)
    uv, d, X = exact_disparities(pair, scene())
    f, b = pair.views[0].fx, pair.baseline
    z = f * b / d  # Z = f b / d
    ray = np.stack([(uv[:, 0] - pair.views[0].cx) / f, (uv[:, 1] - pair.views[0].cy) / f, np.ones(len(uv))], 1)
    expected = z * np.linalg.norm(ray, axis=1)
    np.testing.assert_allclose(range_from_disparity(pair, uv, d), expected, rtol=1e-9)
    np.testing.assert_allclose(expected, np.linalg.norm(X, axis=1), rtol=1e-9)


def test_equirect_range_is_the_law_of_sines_in_angles():
    pair = rectify_pair(synthetic_rig(), kind="equirect", maps=False)
    uv, d, X = exact_disparities(pair, scene())
    f, b = pair.views[0].fx, pair.baseline
    theta_l = (uv[:, 0] - pair.views[0].cx) / f  # angle from the y-z plane
    theta_r = theta_l - d / f
    expected = b * np.cos(theta_r) / np.sin(theta_l - theta_r)
    np.testing.assert_allclose(range_from_disparity(pair, uv, d), expected, rtol=1e-9)
    np.testing.assert_allclose(expected, np.linalg.norm(X, axis=1), rtol=1e-9)


def test_no_range_without_a_positive_disparity():
    pair = rectify_pair(synthetic_rig(), kind="pinhole", maps=False)
    got = range_from_disparity(pair, np.array([[640.0, 400.0]] * 3), np.array([0.0, -2.0, np.nan]))
    assert np.isnan(got).all()


@pytest.fixture(scope="module")
def plane_pair():
    rig = synthetic_rig()
    tex = texture()
    left, _ = render(rig.cameras[0], tex)
    right, _ = render(rig.cameras[1], tex, R_RIGHT_LEFT, -R_RIGHT_LEFT.T @ T_RIGHT_LEFT)
    return rig, left, right


@pytest.mark.parametrize("kind", ["equirect", "pinhole"])
def test_dense_range_of_a_rendered_plane_against_the_truth(plane_pair, kind):
    rig, left, right = plane_pair
    pair = rectify_pair(rig, kind=kind)
    result = depth_from_pair(pair, left, right, SgbmSettings(num_disparities=96))
    truth, _ = true_range(rig.cameras[0])
    both = np.isfinite(result.range) & np.isfinite(truth)
    assert both.mean() > 0.3  # of the left image
    rel = np.abs(result.range[both] - truth[both]) / truth[both]
    assert np.median(rel) <= DENSE_TOLERANCE
    points = result.points()[both]
    np.testing.assert_allclose(np.linalg.norm(points, axis=1), result.range[both], rtol=1e-6)


JY_PAIR = "stereo_pair_025.jpg"  # the board about 0.58 m away: within the default 128 disparities
#: A corner pair whose triangulated point reprojects farther than this (px) from it in either image is a
#: false detection (10 sigma of the jy corners' 0.3 px): pair 027's corner 0 lies 8 px off in one image.
EPIPOLAR_PX = 3.0


def triangulated_square(rig, left, right):
    """The mean side (m) between neighbouring triangulated corners of a jy
    pair, over the corner pairs that pass the epipolar check, and the
    triangulation with the check's mask."""
    common, ia, ib = np.intersect1d(left.ids, right.ids, return_indices=True)
    ra, _ = rig.cameras[0].unproject(left.corners_px[ia])
    rb, _ = rig.cameras[1].unproject(right.corners_px[ib])
    T = rig.T_cam_cam("right", "left")
    tri = triangulate_optimal(ra, rb, pose_rotation(T), T[4:])
    ea, eb = reprojection_errors(rig.cameras[0], left.corners_px[ia], rig.cameras[1], right.corners_px[ib],
                                 tri.X_a, pose_rotation(T), T[4:])
    consistent = np.maximum(ea, eb) <= EPIPOLAR_PX
    grid = np.full((6 * 8, 3), np.nan)
    grid[common[consistent]] = tri.X_a[consistent]
    grid = grid.reshape(6, 8, 3)
    sides = np.concatenate([np.linalg.norm(np.diff(grid, axis=a), axis=-1).ravel() for a in (0, 1)])
    return float(np.nanmean(sides)), tri, ia, consistent


def test_every_jy_pair_gives_the_square(jy):
    rig, pairs = jy
    squares = {name: triangulated_square(rig, *pair)[0] for name, pair in pairs.items()}
    off = {name: f"{100 * (s / 0.0244 - 1):+.2f} %" for name, s in squares.items() if abs(s / 0.0244 - 1) > 0.005}
    assert len(squares) == 34 and not off, off  # the board's 24.4 mm (data README), the 0.5 %
    _, _, _, consistent = triangulated_square(rig, *pairs["stereo_pair_027.jpg"])
    assert (~consistent).sum() == 1  # its false corner, and only it, fails the check


def test_jy_corners_give_the_dense_range(jy):
    rig, pairs = jy
    left, right = pairs[JY_PAIR]
    _, tri, ia, _ = triangulated_square(rig, left, right)
    assert tri.valid.all()
    pair = rectify_pair(rig, kind="equirect")
    result = depth_from_pair(pair, cv2.imread(left.name), cv2.imread(right.name))
    uv = left.corners_px[ia].astype(np.float32)
    dense = cv2.remap(result.range, uv[:, :1], uv[:, 1:], cv2.INTER_LINEAR).ravel()
    sparse = np.linalg.norm(tri.X_a, axis=1)
    assert np.isfinite(dense).mean() > 0.8
    assert np.nanmedian(np.abs(dense - sparse) / sparse) <= DENSE_TOLERANCE
