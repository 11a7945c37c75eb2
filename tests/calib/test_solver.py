"""conica._core.solve: one Ceres solve of the paper's eq. 52 (the robust fit
around it is tested in test_robust_fit.py and cpp/tests/calib).

The data are made with the model core, no images: a 9 x 6 board of 25 mm
squares seen from seeded poses that keep every corner valid and 10 px inside
the image, its corners projected through a known camera (one per model, the
"solver" entries of tests/fixtures/models.json, which the C++ solver tests
read too), optionally with Gaussian noise.
The truth is therefore known exactly; the expected values below are that
truth, never the solver's own output.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import List

import numpy as np
import pytest
from camera_samples import SOLVER_CAMERAS

import conica
from conica import _core

COLS, ROWS, SQUARE = 9, 6, 0.025
N_FRAMES = 20
MARGIN_PX = 10.0
BOARD = np.stack(
    [np.tile(np.arange(COLS), ROWS) * SQUARE, np.repeat(np.arange(ROWS), COLS) * SQUARE, np.zeros(COLS * ROWS)], axis=1
)

# Exact corners: the optimum is the truth; Ceres stops when steps are 1e-10 of
# the parameters, and Gauss-Newton's quadratic convergence leaves less.
PARAM_REL_TOL = 1e-6
POSE_REL_TOL = 1e-6
EXACT_RMS_PX = 1e-6
NOISE_PX = 0.3


#: The camera per model, from the "solver" entries of tests/fixtures/models.json.
LENSES = SOLVER_CAMERAS


def rotation(q: np.ndarray) -> np.ndarray:
    """Rotation matrices of unit quaternions (..., 4) given as w x y z."""
    w, x, y, z = np.moveaxis(q / np.linalg.norm(q, axis=-1, keepdims=True), -1, 0)
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def axis_angle_quaternion(axis: np.ndarray, angle: float) -> np.ndarray:
    axis = axis / np.linalg.norm(axis)
    return np.r_[np.cos(angle / 2), np.sin(angle / 2) * axis]


def quaternion_product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    w1, v1, w2, v2 = a[0], a[1:], b[0], b[1:]
    return np.r_[w1 * w2 - v1 @ v2, w1 * v2 + w2 * v1 + np.cross(v1, v2)]


def board_in_camera(poses: np.ndarray) -> np.ndarray:
    """Board corners in each camera frame, (F, P, 3), for poses (F, 7) qw..tz."""
    return np.einsum("fij,pj->fpi", rotation(poses[:, :4]), BOARD) + poses[:, None, 4:]


@dataclass
class Views:
    poses: np.ndarray  #: true T_cam_board, (F, 7) qw qx qy qz tx ty tz
    frame_index: np.ndarray
    point_index: np.ndarray
    uv: np.ndarray  #: exact corners plus noise


def make_views(cam, n_frames: int, seed: int, noise_px: float = 0.0) -> Views:
    """Each pose puts the board centre on the ray of a random pixel, at a
    distance where the board spans about a third of the image width, tilted
    up to 45 degrees; it is kept only if every corner lands validly inside."""
    rng = np.random.default_rng(seed)
    w, h = cam.size
    distance = cam.params[0] * (COLS - 1) * SQUARE / (w / 3)
    centre = BOARD.mean(axis=0)
    poses: List[np.ndarray] = []
    while len(poses) < n_frames:
        pixel = rng.uniform([MARGIN_PX, MARGIN_PX], [w - MARGIN_PX, h - MARGIN_PX])
        ray, ok = cam.unproject(pixel)
        if not ok:
            continue
        # Board z (its normal, into the scene) along the ray, then tilted and rolled.
        axis = np.cross([0.0, 0.0, 1.0], ray)
        face = axis_angle_quaternion(axis, np.arccos(ray[2])) if np.linalg.norm(axis) > 1e-12 else np.r_[1.0, 0, 0, 0]
        tilt = axis_angle_quaternion(np.r_[rng.uniform(-0.5, 0.5, 2), 0.0], 0.785 * rng.uniform())
        roll = axis_angle_quaternion(np.r_[0.0, 0.0, 1.0], np.pi / 6 * rng.uniform(-0.5, 0.5))
        q = quaternion_product(quaternion_product(face, tilt), roll)
        t = distance * rng.uniform(0.8, 1.3) * ray - rotation(q) @ centre
        uv, valid = cam.project(BOARD @ rotation(q).T + t)
        inside = valid.all() and (uv >= MARGIN_PX).all() and (uv[:, 0] <= w - 1 - MARGIN_PX).all()
        if inside and (uv[:, 1] <= h - 1 - MARGIN_PX).all():
            poses.append(np.r_[q, t])
    poses_arr = np.array(poses)
    uv, _ = cam.project(board_in_camera(poses_arr))
    n_points = len(BOARD)
    return Views(
        poses=poses_arr,
        frame_index=np.repeat(np.arange(n_frames), n_points).astype(np.int32),
        point_index=np.tile(np.arange(n_points), n_frames).astype(np.int32),
        uv=uv.reshape(-1, 2) + noise_px * rng.standard_normal((n_frames * n_points, 2)),
    )


def perturbed(poses: np.ndarray, seed: int) -> np.ndarray:
    """The poses turned by 1 degree and moved by 1 cm: a start for the solver."""
    rng = np.random.default_rng(seed)
    out = poses.copy()
    for p in out:
        p[:4] = quaternion_product(axis_angle_quaternion(rng.standard_normal(3), 0.017), p[:4])
        step = rng.standard_normal(3)
        p[4:] += 0.01 * step / np.linalg.norm(step)
    return out


def camera(model: str, params=None):
    lens = LENSES[model]
    return conica.MODELS[model].from_params(np.array(lens.truth if params is None else params, float), size=lens.size)


def keys(views: Views) -> np.ndarray:
    """Observation keys (camera, frame, target, point): one camera, one target."""
    k = np.zeros((len(views.uv), 4), dtype=np.int32)
    k[:, 1], k[:, 3] = views.frame_index, views.point_index
    return k


def solve(model: str, views: Views, params, poses, **kwargs):
    """_core.solve's dict, with params (N,), poses (F, 7), valid (M,) and the
    covariance of the one camera unpacked."""
    kwargs.setdefault("fixed", list(LENSES[model].fixed))
    kwargs.setdefault("threads", 1)
    r = _core.solve(cameras=[camera(model, params)._impl], fixed=[kwargs.pop("fixed")],
                    T_cam_rig=np.array([[1.0, 0, 0, 0, 0, 0, 0]]), targets=[BOARD], num_frames=len(poses),
                    keys=keys(views), uv=views.uv, T_rig_target=np.asarray(poses, float), **kwargs)
    r["params"] = np.asarray(r["cameras"][0].params)
    r["poses"] = r["T_rig_target"]
    r["valid"] = np.isfinite(r["residuals"]).all(axis=1)
    r["covariance"], r["covariance_message"] = r["covariance"][0], r["covariance_message"][0]
    return r


def rms(result) -> float:
    return float(np.sqrt(np.mean(result["residuals"] ** 2)))


def angle_between(q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Rotation angle between unit quaternions (..., 4), radians."""
    dots = np.abs(np.sum(q1 * q2, axis=-1)) / (np.linalg.norm(q1, axis=-1) * np.linalg.norm(q2, axis=-1))
    return 2 * np.arccos(np.clip(dots, -1, 1))


@pytest.fixture(scope="module")
def eucm_exact() -> Views:
    return make_views(camera("eucm"), N_FRAMES, seed=101)


@pytest.mark.parametrize("model", list(LENSES))
def test_exact_corners_from_a_perturbed_start_give_the_truth(model):
    lens = LENSES[model]
    views = make_views(camera(model), N_FRAMES, seed=102)
    r = solve(model, views, lens.start, perturbed(views.poses, 103), loss="none")
    assert r["converged"], r["message"]
    truth = np.array(lens.truth)
    # A parameter whose truth is 0 (eucm_spline's control values, in pixels) to within PARAM_REL_TOL,
    # every other one relatively.
    zero = truth == 0
    np.testing.assert_allclose(r["params"][~zero], truth[~zero], rtol=PARAM_REL_TOL, atol=0)
    np.testing.assert_allclose(r["params"][zero], 0.0, rtol=0, atol=PARAM_REL_TOL)
    assert angle_between(r["poses"][:, :4], views.poses[:, :4]).max() < POSE_REL_TOL
    t_err = np.linalg.norm(r["poses"][:, 4:] - views.poses[:, 4:], axis=1)
    assert (t_err <= POSE_REL_TOL * np.linalg.norm(views.poses[:, 4:], axis=1)).all()
    assert rms(r) < EXACT_RMS_PX
    assert r["valid"].all()


def test_result_layout(eucm_exact):
    r = solve("eucm", eucm_exact, LENSES["eucm"].start, perturbed(eucm_exact.poses, 104))
    m, f = len(eucm_exact.uv), len(eucm_exact.poses)
    assert r["params"].shape == (6,) and r["poses"].shape == (f, 7)
    assert r["residuals"].shape == (m, 2) and r["valid"].shape == (m,) and r["valid"].dtype == bool
    assert r["covariance"].shape == (6, 6) and r["covariance_message"] == "ok"
    assert isinstance(r["iterations"], int) and r["iterations"] > 0
    assert isinstance(r["converged"], bool) and isinstance(r["message"], str)
    assert 0 < r["solve_s"] < 10 and r["final_cost"] < r["initial_cost"]


def test_residuals_are_projected_minus_observed_with_poses_as_qw_first(eucm_exact):
    """The returned poses (qw qx qy qz tx ty tz) and params, pushed through the
    model in numpy, reproduce the returned residuals."""
    views = make_views(camera("eucm"), 5, seed=105, noise_px=NOISE_PX)
    r = solve("eucm", views, LENSES["eucm"].start, perturbed(views.poses, 106))
    uv, valid = camera("eucm", r["params"]).project(board_in_camera(r["poses"]))
    assert valid.all()
    np.testing.assert_allclose(r["residuals"], uv.reshape(-1, 2) - views.uv, atol=1e-9)


def test_noisy_corners_give_errors_within_the_reported_deviations():
    """One draw of 0.3 px noise: each parameter within 3 reported standard
    deviations of the truth (fails ~0.3 % of the time per parameter for a
    correct covariance), and the residual RMS within 10 % of 0.3 px."""
    lens = LENSES["eucm"]
    views = make_views(camera("eucm"), N_FRAMES, seed=107, noise_px=NOISE_PX)
    r = solve("eucm", views, lens.start, perturbed(views.poses, 108))
    assert r["converged"], r["message"]
    stddev = np.sqrt(np.diag(r["covariance"]))
    z = np.abs(r["params"] - np.array(lens.truth)) / stddev
    assert (z < 3).all(), dict(zip(conica.EUCM.param_names, z))
    assert rms(r) == pytest.approx(NOISE_PX, rel=0.1)


def test_reported_deviations_match_the_monte_carlo_spread(eucm_exact):
    """Over 20 noise draws on the same views, the spread of each estimate is
    within a factor 1.5 of the reported standard deviation (with 20 draws the
    sample deviation itself scatters by ~16 %)."""
    lens = LENSES["eucm"]
    start = perturbed(eucm_exact.poses, 109)
    estimates, reported = [], []
    for seed in range(20):
        noise = np.random.default_rng(1000 + seed).standard_normal(eucm_exact.uv.shape)
        noisy = Views(eucm_exact.poses, eucm_exact.frame_index, eucm_exact.point_index,
                      eucm_exact.uv + NOISE_PX * noise)
        r = solve("eucm", noisy, lens.start, start)
        assert r["converged"], r["message"]
        estimates.append(r["params"])
        reported.append(np.sqrt(np.diag(r["covariance"])))
    ratio = np.std(estimates, axis=0, ddof=1) / np.mean(reported, axis=0)
    assert ((ratio > 1 / 1.5) & (ratio < 1.5)).all(), dict(zip(conica.EUCM.param_names, ratio))


def test_fixed_parameters_keep_their_start_value_and_zero_covariance(eucm_exact):
    start = np.array(LENSES["eucm"].start)
    r = solve("eucm", eucm_exact, start, perturbed(eucm_exact.poses, 110), fixed=["beta", "u0"])
    assert r["converged"], r["message"]
    assert r["params"][5] == start[5] and r["params"][2] == start[2]
    assert r["params"][0] != start[0]
    cov = r["covariance"]
    assert not cov[[2, 5]].any() and not cov[:, [2, 5]].any()
    assert (np.diag(cov)[[0, 1, 3, 4]] > 0).all()


def test_all_intrinsics_fixed_refits_the_poses_only(eucm_exact):
    truth = np.array(LENSES["eucm"].truth)
    r = solve("eucm", eucm_exact, truth, perturbed(eucm_exact.poses, 111), fixed=list(conica.EUCM.param_names))
    assert r["converged"], r["message"]
    assert (r["params"] == truth).all()
    assert angle_between(r["poses"][:, :4], eucm_exact.poses[:, :4]).max() < POSE_REL_TOL
    assert not r["covariance"].any() and r["covariance_message"] == "all intrinsics are fixed"


def test_the_alpha_bound_holds_when_the_data_want_more():
    """Corners made by eq. 11 with alpha = 1.05, beyond EUCM's upper bound 1:
    the solution sits exactly on the bound."""
    fu, fv, u0, v0, _, beta = LENSES["eucm"].truth
    alpha = 1.05
    views = make_views(camera("eucm", (fu, fv, u0, v0, 1.0, beta)), N_FRAMES, seed=112)
    X = board_in_camera(views.poses).reshape(-1, 3)
    eta = alpha * np.sqrt(beta * (X[:, 0] ** 2 + X[:, 1] ** 2) + X[:, 2] ** 2) + (1 - alpha) * X[:, 2]
    views.uv = np.stack([fu * X[:, 0] / eta + u0, fv * X[:, 1] / eta + v0], axis=1)
    r = solve("eucm", views, (fu, fv, u0, v0, 0.9, beta), views.poses, loss="none")
    assert r["converged"], r["message"]
    assert r["params"][4] == conica.EUCM.upper_bounds[4]


def test_rank_deficiency_gives_no_covariance_and_says_why():
    """One fronto-parallel view of a plain pinhole: focal length trades off
    exactly against distance."""
    cam = conica.Pinhole.from_params(np.r_[800, 800, 640, 480, np.zeros(8)], size=(1280, 960))
    pose = np.array([[1.0, 0, 0, 0, -0.1, -0.06, 0.5]])
    uv, _ = cam.project(BOARD + pose[0, 4:])
    views = Views(pose, np.zeros(len(BOARD), np.int32), np.arange(len(BOARD), dtype=np.int32), uv + 0.05)
    r = solve("pinhole", views, cam.params, pose, fixed=list(conica.Pinhole.param_names[4:]))
    assert r["covariance"] is None
    assert "rank deficient" in r["covariance_message"]


def _valid_arguments() -> dict:
    views = make_views(camera("eucm"), 3, seed=113)
    return dict(cameras=[camera("eucm")._impl], fixed=[[]], T_cam_rig=np.array([[1.0, 0, 0, 0, 0, 0, 0]]),
                targets=[BOARD], num_frames=3, keys=keys(views), uv=views.uv, T_rig_target=views.poses.copy())


def _set(key, value):
    return lambda a: a.update({key: value})


def _set_item(key, index, value):
    return lambda a: a[key].__setitem__(index, value)


BAD_INPUTS = {  # name: (edit of valid arguments, exception, expected part of the message)
    "not a camera": (_set("cameras", ["eucm"]), TypeError, "expected camera model objects"),
    "unknown fixed name": (_set("fixed", [["xi"]]), ValueError, "'xi' is not a parameter of eucm"),
    "unknown loss": (_set("loss", "l1"), ValueError, "loss must be 'none', 'huber' or 'cauchy'"),
    "board shape": (_set("targets", [BOARD[:, :2].copy()]), TypeError, "incompatible function arguments"),
    "uv rows": (lambda a: a.update(uv=a["uv"][:-1].copy()), ValueError, "uv must have one row per observation key"),
    "pose shape": (_set("T_rig_target", np.zeros((3, 6))), TypeError, "incompatible function arguments"),
    "pose count": (_set("T_rig_target", np.zeros((2, 7))), ValueError, "one row per frame and target"),
    "camera 0 moved": (_set("T_cam_rig", np.array([[1.0, 0, 0, 0, 0.1, 0, 0]])), ValueError,
                       "cameras[0].T_cam_rig must be the identity"),
    "frame out of range": (_set_item("keys", (7, 1), 3), ValueError, "observation 7: frame 3 is outside [0, 3)"),
    "point out of range": (_set_item("keys", (8, 3), 54), ValueError, "observation 8: point 54 is outside [0, 54)"),
    "camera out of range": (_set_item("keys", (9, 0), 1), ValueError, "observation 9: camera 1 is outside [0, 1)"),
    "twice": (_set_item("keys", (1, 3), 0), ValueError, "sees point 0 of target 0 twice in frame 0"),
    "used without a pose": (_set_item("T_rig_target", (1, 0), np.nan), ValueError,
                            "is used, but its view (frame 1, target 0) has no pose"),
    "not projecting at the start": (_set_item("T_rig_target", (1, 6), -1.0), ValueError,
                                    "54 observations do not project validly"),
}


@pytest.mark.parametrize("case", list(BAD_INPUTS))
def test_bad_input_raises_an_error_naming_the_problem(case):
    edit, error, message = BAD_INPUTS[case]
    arguments = _valid_arguments()
    edit(arguments)
    with pytest.raises(error) as info:
        _core.solve(**arguments)
    assert message in str(info.value)
