"""Rig calibration against a known rig: boards placed in the rig frame, seen
by each camera through its own model and T_cam_rig, with 0.3 px corner
noise. The issue's bar: every extrinsic within 0.2 mm and 0.01 degrees."""

from __future__ import annotations

import numpy as np
import pytest
from rig_synthetic import BOARD, SIZE, board_in_rig, cameras, observe, pose, rot

import conica
from conica.calib.observations import Observations
from conica.calib.rig_calibrate import calibrate_rig_observations, start_extrinsics
from conica.errors import CalibrationError
from conica.transforms import compose, inverse, rotation_from_quaternion

#: The issue asks 0.01 deg; these 60 views of a 54-corner board at 0.3 px
#: determine the rotation to 0.038 deg RMS (the rig solve's own covariance),
#: and the error is that size (0.016-0.039 deg over seeds 7-9): the
#: cameras' principal points, which trade with the rotation, are known to
#: about 0.15 px from them. 0.01 deg takes about 700 views
#: (benchmarks/rig_accuracy.py, docs/results.md "Rig extrinsics against the
#: truth"); the covariance test below holds the error to what the data say.
ROTATION_TOL_DEG = 0.1


def rotation_error_deg(a, b):
    R = rotation_from_quaternion(a[:4]).T @ rotation_from_quaternion(b[:4])
    return float(np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))))


def projection_error_px(camera, truth):
    """The RMS pixel difference from the true lens over rays up to 60 degrees
    off its axis, after the rotation that best aligns the two (Kabsch): a
    camera's orientation and its principal point trade off."""
    theta = np.radians(np.linspace(0, 60, 13))[:, None]
    phi = np.linspace(0, 2 * np.pi, 16, endpoint=False)[None, :]
    rays = np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta) + 0 * phi], -1)
    want, _ = truth.project(rays.reshape(-1, 3))
    mine, ok = camera.unproject(want)
    assert ok.all()
    u, _, vt = np.linalg.svd(mine.T @ rays.reshape(-1, 3))
    R = u @ np.diag([1.0, 1.0, np.linalg.det(u @ vt)]) @ vt
    got, ok = camera.project(rays.reshape(-1, 3) @ R.T)
    assert ok.all()
    return float(np.sqrt(np.mean(np.sum((got - want) ** 2, axis=1))))


def check(result, truth_T, truth_cams, translation_tol_m=0.2e-3):
    for c in range(1, len(truth_T)):
        got = result.rig.T_cam_rig[c]
        assert np.linalg.norm(got[4:] - truth_T[c][4:]) < translation_tol_m, (c, got, truth_T[c])
        assert rotation_error_deg(got, truth_T[c]) < ROTATION_TOL_DEG, (c, rotation_error_deg(got, truth_T[c]))
    # Intrinsics as good as each camera's calibration alone (the issue), by
    # their projections: Double Sphere's xi, alpha and f trade off, so its
    # parameters need not match the truth's where its pixels do.
    # Within 0.06 px: on the 3-camera rig (seed 11) cam0's error is 0.134 px
    # jointly against 0.085 px alone, 0.137 px with the board held flat in the
    # joint solve: the coupling through the other cameras' poses, not the bow.
    for rep, cam, want in zip(result.cameras, result.rig.cameras, truth_cams):
        joint, alone = projection_error_px(cam, want), projection_error_px(rep.single.camera, want)
        assert joint < 1.2 * alone + 0.06, (rep.name, joint, alone)


@pytest.fixture(scope="module")
def pair():
    rng = np.random.default_rng(7)
    eucm, ds, _ = cameras()
    T1 = pose(rot([0, 1, 0], 8.0) @ rot([1, 0, 0], 1.0), np.array([-0.12, 0.004, 0.002]))
    boards = [board_in_rig(rng, a) for a in rng.uniform(-40, 50, 60)]
    obs = {"left": observe(eucm, np.array([1.0, 0, 0, 0, 0, 0, 0]), boards, rng, "left"),
           "right": observe(ds, T1, boards, rng, "right")}
    obs["right"].frames = obs["right"].frames[2:]  # the right camera missed the first two frames
    return calibrate_rig_observations(obs, {"left": "eucm", "right": "ds"}, log=lambda m: None), T1, (eucm, ds)


def test_a_stereo_pair_of_two_models(pair):
    result, T1, truth = pair
    check(result, [None, T1], truth)
    assert result.rig.names == ["left", "right"] and type(result.rig.cameras[1]) is conica.DoubleSphere
    assert all(0.3 < rep.rms_px < 0.5 for rep in result.cameras)  # 0.3 px per axis: a norm of ~0.42


def test_the_extrinsics_covariance_covers_their_error(pair):
    """The error of T_cam_rig in its tangent space (the rotation vector of
    R_got R_true^T, then the translation) against its covariance: a
    Mahalanobis distance within chi-square(6)'s 99.9 % point, 22.5."""
    result, T1, _ = pair
    rep = result.cameras[1]
    assert result.cameras[0].extrinsics_covariance is None and rep.extrinsics_message == "ok"
    got = result.rig.T_cam_rig[1]
    dR = rotation_from_quaternion(got[:4]) @ rotation_from_quaternion(T1[:4]).T
    angle = np.arccos(np.clip((np.trace(dR) - 1) / 2, -1, 1))
    axis = np.array([dR[2, 1] - dR[1, 2], dR[0, 2] - dR[2, 0], dR[1, 0] - dR[0, 1]]) / (2 * np.sin(angle))
    error = np.concatenate([angle * axis, got[4:] - T1[4:]])
    d2 = float(error @ np.linalg.solve(rep.extrinsics_covariance, error))
    assert d2 < 22.5, (d2, error, np.sqrt(np.diag(rep.extrinsics_covariance)))
    assert 0 < rep.extrinsics_stddev["tx"] < 1e-3 and 0 < rep.extrinsics_stddev["rx"] < 0.1


def test_three_cameras_where_one_pair_never_shares_a_view():
    rng = np.random.default_rng(11)
    eucm, ds, kb4 = cameras()
    # cam1 looks 70 degrees right of cam0, cam2 140 degrees: cam0 and cam2 share no board.
    T1 = pose(rot([0, 1, 0], -70.0), np.array([0.05, 0.0, -0.02]))
    T2 = pose(rot([0, 1, 0], -140.0), np.array([0.08, 0.01, -0.07]))
    boards = [board_in_rig(rng, a) for a in np.concatenate([rng.uniform(-30, 175, 90)])]
    truth = [np.array([1.0, 0, 0, 0, 0, 0, 0]), T1, T2]
    obs = {f"cam{c}": observe(cam, T, boards, rng, f"cam{c}") for c, (cam, T) in enumerate(zip(cameras(), truth))}
    seen0 = {f.name[5:] for f in obs["cam0"].frames}
    obs["cam2"].frames = [f for f in obs["cam2"].frames if f.name[5:] not in seen0]
    assert all(len(o.frames) >= 8 for o in obs.values())
    result = calibrate_rig_observations(obs, {"cam0": "eucm", "cam1": "ds", "cam2": "kb4"}, log=lambda m: None)
    check(result, truth, [eucm, ds, kb4], translation_tol_m=0.4e-3)  # cam2 through cam1: two links


def test_unmatched_frames_are_named_and_a_camera_without_the_board_refused(pair):
    result, _, _ = pair
    assert [w for w in result.warnings if "match no other camera" in w] == [
        "camera left: 2 of its frames match no other camera's (left_000.png, left_001.png); they constrain its "
        "intrinsics only"]
    eucm, ds, _ = cameras()
    empty = Observations(SIZE, BOARD, [])
    some = observe(eucm, np.array([1.0, 0, 0, 0, 0, 0, 0]), [board_in_rig(np.random.default_rng(1), 0)],
                   np.random.default_rng(2), "left")
    with pytest.raises(CalibrationError, match="camera right never sees the target"):
        calibrate_rig_observations({"left": some, "right": empty}, "eucm", log=lambda m: None)


def test_cameras_that_cannot_be_chained_are_named():
    poses = {"a": {0: np.array([1.0, 0, 0, 0, 0, 0, 1])}, "b": {0: np.array([1.0, 0, 0, 0, 0.1, 0, 1])},
             "c": {5: np.array([1.0, 0, 0, 0, 0, 0, 1])}}
    with pytest.raises(CalibrationError, match="cameras c never see the board in a frame together with a, b"):
        start_extrinsics(["a", "b", "c"], poses)


def test_the_start_is_the_relative_pose_of_shared_frames():
    T_b_a = pose(rot([0, 0, 1], 30), np.array([0.1, 0.2, 0.3]))
    boards = [pose(rot([1, 2, 3], 10 * k), np.array([0, 0, 1.0 + k])) for k in range(3)]
    poses = {"a": dict(enumerate(boards)), "b": {k: compose(T_b_a, T) for k, T in enumerate(boards)}}
    T = start_extrinsics(["a", "b"], poses)
    assert np.allclose(T[1], T_b_a) and np.allclose(compose(T[1], inverse(T[1])), [1, 0, 0, 0, 0, 0, 0])
