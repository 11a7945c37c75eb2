"""Quaternions and the plane-to-sphere homography pose (conica.calib.poses).

The truth is constructed directly (rotations from an axis and an angle,
rays as the normalised camera-frame points), so nothing is taken from the
code under test."""

from __future__ import annotations

import numpy as np
import pytest

from conica.calib.poses import pose_from_rays, poses_from_rays
from conica.transforms import quaternion_from_rotation, rotation_from_quaternion, transform

#: Exact rays: the DLT is exact up to floating point (a 9x9 eigenproblem).
EXACT_TOL = 1e-9


def rodrigues(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


@pytest.mark.parametrize("angle", [0.0, 1e-8, 0.7, np.pi / 2, np.pi - 1e-6, np.pi])
def test_quaternion_round_trip(angle):
    rng = np.random.default_rng(11)
    for _ in range(5):
        R = rodrigues(rng.normal(size=3), angle)
        q = quaternion_from_rotation(R)
        assert q[0] >= 0 and np.isclose(np.linalg.norm(q), 1.0)
        np.testing.assert_allclose(rotation_from_quaternion(q), R, atol=1e-12)


def test_quaternion_of_a_quarter_turn_about_z():
    # Hamilton: a turn by theta about z is (cos(theta/2), 0, 0, sin(theta/2)).
    q = quaternion_from_rotation(rodrigues([0, 0, 1], np.pi / 2))
    np.testing.assert_allclose(q, [np.sqrt(0.5), 0, 0, np.sqrt(0.5)], atol=1e-15)


def board_grid(cols=9, rows=6, s=0.03):
    c, r = np.meshgrid(np.arange(cols), np.arange(rows))
    return np.stack([c.ravel() * s, r.ravel() * s], axis=1)


@pytest.mark.parametrize("view_deg", [0.0, 60.0, 100.0, 150.0])
def test_pose_from_exact_rays_at_any_angle(view_deg):
    # The board centre on a ray view_deg from the optical axis, tilted: past
    # 90 deg a pinhole PnP on undistorted points has nothing to work with.
    xy = board_grid()
    R = rodrigues([0.3, 1.0, 0.2], np.radians(view_deg)) @ rodrigues([1, 0, 0], 0.3)
    t = rodrigues([0.3, 1.0, 0.2], np.radians(view_deg)) @ np.array([0.0, 0.0, 0.5]) - R @ [0.12, 0.075, 0]
    X = np.column_stack([xy, np.zeros(len(xy))]) @ R.T + t
    rays = X / np.linalg.norm(X, axis=1, keepdims=True)
    pose = pose_from_rays(xy, rays)
    np.testing.assert_allclose(rotation_from_quaternion(pose[:4]), R, atol=EXACT_TOL)
    np.testing.assert_allclose(pose[4:], t, atol=EXACT_TOL)
    np.testing.assert_allclose(transform(pose, np.column_stack([xy, np.zeros(len(xy))])), X, atol=EXACT_TOL)


def test_degenerate_frames_have_no_pose():
    xy = board_grid()
    X = np.column_stack([xy, np.full(len(xy), 0.5)])
    rays = X / np.linalg.norm(X, axis=1, keepdims=True)
    collinear = np.column_stack([xy[:9, 0], np.zeros(9)])
    rays_line = np.column_stack([collinear, np.full(9, 0.5)])
    rays_line /= np.linalg.norm(rays_line, axis=1, keepdims=True)
    board = np.vstack([xy[:4], collinear, xy])
    all_rays = np.vstack([rays[:4], rays_line, rays])
    frame = np.concatenate([np.zeros(4, int), np.ones(9, int), np.full(len(xy), 2)])
    poses = poses_from_rays(board, all_rays, frame, 3)
    assert np.isnan(poses[0]).all(), "4 corners are too few"
    assert np.isnan(poses[1]).all(), "collinear corners fix no pose"
    np.testing.assert_allclose(poses[2, 4:], [0, 0, 0.5], atol=EXACT_TOL)
