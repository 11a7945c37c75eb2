"""Stereo rectification (issue 12 part 3): rows are epipolar, exactly on a
synthetic rig and within the issue's bounds on the 34 jy pairs."""

import numpy as np
import pytest

import conica
from conica.rig import Rig
from conica.stereo import rectify_pair, rectifying_rotation, row_differences
from conica.transforms import make_pose, quaternion_from_rotation, rotation_from_rotvec

#: a pose of the right camera: turned 6 deg about a tilted axis, 12 cm to the right and a little off
R_RIGHT_LEFT = rotation_from_rotvec(np.radians(6.0) * np.array([0.3, 0.9, 0.3]) / np.linalg.norm([0.3, 0.9, 0.3]))
T_RIGHT_LEFT = np.array([-0.12, 0.004, -0.003])


def synthetic_rig():
    left = conica.EUCM(fu=350.0, fv=352.0, u0=642.0, v0=398.0, alpha=0.62, beta=1.05, size=(1280, 800))
    right = conica.DoubleSphere(fu=300.0, fv=301.0, u0=636.0, v0=404.0, xi=-0.15, alpha=0.58, size=(1280, 800))
    pose = np.concatenate([quaternion_from_rotation(R_RIGHT_LEFT), T_RIGHT_LEFT])
    return Rig(["left", "right"], [left, right], np.stack([make_pose(np.eye(3), np.zeros(3)), pose]))


def scene(n=300, seed=3):
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, 3))
    d[:, 2] = np.abs(d[:, 2]) + 0.3
    return d / np.linalg.norm(d, axis=1, keepdims=True) * rng.uniform(0.5, 8.0, size=(n, 1))


def test_the_rectified_x_axis_is_the_baseline_and_y_is_square_to_it():
    R_left_rect, R_right_rect, baseline = rectifying_rotation(synthetic_rig(), "left", "right")
    centre = -R_RIGHT_LEFT.T @ T_RIGHT_LEFT  # the right centre in the left frame, by hand
    np.testing.assert_allclose(R_left_rect[:, 0], centre / np.linalg.norm(centre), atol=1e-12)
    np.testing.assert_allclose(baseline, np.linalg.norm(T_RIGHT_LEFT), rtol=1e-12)
    np.testing.assert_allclose(R_left_rect.T @ R_left_rect, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(R_right_rect, R_RIGHT_LEFT @ R_left_rect, atol=1e-12)
    assert R_left_rect[1, 1] > 0.99  # the new y stays near the camera's y


@pytest.mark.parametrize("kind", ["pinhole", "equirect", "cylindrical"])
def test_points_land_on_the_same_row_of_both_views(kind):
    rig = synthetic_rig()
    pair = rectify_pair(rig, kind=kind, maps=False)
    X = scene()
    uv_l, ok_l = rig.cameras[0].project(X)
    uv_r, ok_r = rig.cameras[1].project(X @ R_RIGHT_LEFT.T + T_RIGHT_LEFT)
    diff = row_differences(pair, uv_l[ok_l & ok_r], uv_r[ok_l & ok_r])
    finite = np.isfinite(diff)
    assert finite.sum() > 100
    assert np.abs(diff[finite]).max() < 1e-6


def test_an_equirect_pair_past_180_degrees():
    # Columns span 180 deg (pole to pole on the baseline), rows 360 deg about it: points behind the views'
    # image plane still share a row.
    rig = synthetic_rig()
    pair = rectify_pair(rig, kind="equirect", size=(600, 1200), fov_deg=180, maps=False)
    X = np.array([[0.5, 0.2, -0.3], [-1.0, -0.1, -0.2], [2.0, 0.5, 1.0]])
    rays = X @ pair.R_left_rect  # into the rectified frame
    assert (rays[:2, 2] < 0).all()  # two of them behind the views' image plane
    uv_l, ok_l = rig.cameras[0].project(X)
    uv_r, ok_r = rig.cameras[1].project(X @ R_RIGHT_LEFT.T + T_RIGHT_LEFT)
    assert (ok_l & ok_r).all()
    assert np.abs(row_differences(pair, uv_l, uv_r)).max() < 1e-6


def test_a_rig_of_one_camera_and_unknown_names_are_refused():
    rig = synthetic_rig()
    one = Rig(["left"], [rig.cameras[0]], rig.T_cam_rig[:1])
    with pytest.raises(conica.errors.InputError, match="needs two cameras"):
        rectify_pair(one)
    with pytest.raises(conica.errors.InputError, match="no camera 'middle'"):
        rectify_pair(rig, "left", "middle")


#: the issue's bounds on the row difference of the jy corners after rectification
MEDIAN_BOUND_PX, P95_BOUND_PX = 0.3, 0.8


def jy_row_differences(rig, pairs, kind):
    pair = rectify_pair(rig, kind=kind, maps=False)
    diffs = []
    for left, right in pairs.values():
        _, ia, ib = np.intersect1d(left.ids, right.ids, return_indices=True)
        diffs.append(row_differences(pair, left.corners_px[ia], right.corners_px[ib]))
    return np.abs(np.concatenate(diffs))


@pytest.mark.parametrize("kind", ["pinhole", "equirect", "cylindrical"])
def test_jy_rows_agree_within_the_issue_bounds(jy, kind):
    rig, pairs = jy
    assert len(pairs) == 34
    d = jy_row_differences(rig, pairs, kind)
    assert np.isfinite(d).all() and d.size > 1500
    assert np.median(d) <= MEDIAN_BOUND_PX
    assert np.percentile(d, 95) <= P95_BOUND_PX


def test_the_default_focal_is_the_cameras_own_near_the_axis():
    """A pixel of the views spans what a pixel of the cameras spans at their
    axes. UCM's fu is not that: eq. 6 gives m = x / (z + xi rho), which is
    x / ((1 + xi) z) near the axis, so fu 600 with xi 1 is 300 px per unit
    there (and a 6-pixel step of 0.01 rad in the views must be 3 pixels)."""
    ucm = [conica.UCM(fu=600.0, fv=600.0, u0=640.0, v0=400.0, xi=1.0, size=(1280, 800)) for _ in range(2)]
    pose = np.concatenate([quaternion_from_rotation(np.eye(3)), [-0.1, 0.0, 0.0]])
    rig = Rig(["left", "right"], ucm, np.stack([make_pose(np.eye(3), np.zeros(3)), pose]))
    for kind in ("pinhole", "equirect"):
        view = rectify_pair(rig, kind=kind, maps=False).views[0]
        uv, ok = view.project(np.array([[0.0, 0.0, 1.0], [0.01, 0.0, 1.0]]))
        assert ok.all()
        assert abs((uv[1, 0] - uv[0, 0]) / 0.01 - 300.0) < 0.01, (kind, uv)
