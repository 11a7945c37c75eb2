"""Golden values from sources independent of conica: the points of
tests/fixtures/models.json whose pixels were derived by hand (their
derivations are in the file), pycolmap 4.2's EUCM camera, OpenCV's fisheye,
pinhole and omnidir modules, and the papers' equations written out by hand
here (EUCM eq. 11 and 37, Double Sphere's projection and inverse), plus the
exact UCM -> EUCM correspondence.

Pixel conventions: conica and OpenCV put the centre of the top-left pixel at
(0, 0); COLMAP puts it at (0.5, 0.5) (COLMAP's documented image coordinate
convention). A COLMAP camera of principal point (cx, cy) is therefore the
conica camera with u0 = cx - 0.5, v0 = cy - 0.5, and its pixels are conica's
plus 0.5: both conversions are written out below.
"""

from __future__ import annotations

import math

import cv2
import numpy as np
import pycolmap
import pytest
from camera_samples import GOLDEN, SAMPLES
from sampling import ray_angle, sphere_directions

import conica

COLMAP_PIXEL_CENTRE = 0.5
# Both sides compute the same closed forms in double precision; pixels of up
# to a few thousand px agree to rounding, ~1e-12 px.
CLOSED_FORM_PX = 1e-9
CLOSED_FORM_RAY = 1e-12
# Pixels far out on an asymptote (1e7 px for Table I's DF6HA-1B) carry a few
# ulps of their own size from the order of the operations.
CLOSED_FORM_RTOL = 8 * np.finfo(float).eps
# Iterative inverses (conica: to 1e-10 px; OpenCV: to the criteria below).
ITERATIVE_NORMALISED = 1e-9
CONVERGE = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 200, 1e-15)
N = 4000


def _image_grid(camera: conica.CameraModel, step: int = 16) -> np.ndarray:
    w, h = camera.size
    u, v = np.meshgrid(np.arange(0, w, step, dtype=float), np.arange(0, h, step, dtype=float))
    return np.stack([u, v], axis=-1).reshape(-1, 2)


def _K(camera: conica.CameraModel) -> np.ndarray:
    fu, fv, u0, v0 = camera.params[:4]
    return np.array([[fu, 0.0, u0], [0.0, fv, v0], [0.0, 0.0, 1.0]])


def _perspective(rays: np.ndarray) -> np.ndarray:
    return rays[:, :2] / rays[:, 2:3]


# --- The fixture's golden values ---------------------------------------------

def test_every_model_has_a_golden_value(model):
    assert any(g.model == model for g in GOLDEN.values()), f"{model!r} has no golden value in the fixture file"


@pytest.mark.parametrize("golden_id", GOLDEN)
def test_golden_point_projects_to_its_hand_derived_pixel_and_back(golden_id):
    g = GOLDEN[golden_id]
    cam = conica.MODELS[g.model].from_params(g.params)
    uv, valid = cam.project(np.array(g.X))
    assert valid
    np.testing.assert_allclose(uv, g.uv, rtol=0, atol=CLOSED_FORM_PX)
    ray, ok = cam.unproject(np.array(g.uv))
    assert ok
    np.testing.assert_allclose(ray, np.array(g.X) / np.linalg.norm(g.X), rtol=0, atol=CLOSED_FORM_RAY)


# --- EUCM against pycolmap ---------------------------------------------------

def _colmap_eucm(camera: conica.CameraModel) -> pycolmap.Camera:
    fu, fv, u0, v0, alpha, beta = camera.params
    w, h = camera.size
    return pycolmap.Camera(model="EUCM", width=w, height=h,
                           params=[fu, fv, u0 + COLMAP_PIXEL_CENTRE, v0 + COLMAP_PIXEL_CENTRE, alpha, beta])


EUCM_IDS = [k for k in SAMPLES if SAMPLES[k].model == "eucm"]


@pytest.mark.parametrize("sample_id", EUCM_IDS)
def test_eucm_projection_matches_pycolmap(sample_id):
    cam = SAMPLES[sample_id].camera()
    X = sphere_directions(N)
    X = X[X[:, 2] != 0]  # pycolmap divides by z first (NaN at z = 0)
    uv, valid = cam.project(X)
    # Without its cheirality check pycolmap projects rays behind the camera as well.
    colmap_uv = _colmap_eucm(cam).img_from_cam(X, check_cheirality=False) - COLMAP_PIXEL_CENTRE
    np.testing.assert_allclose(uv[valid], colmap_uv[valid], rtol=0, atol=CLOSED_FORM_PX)
    if SAMPLES[sample_id].past_90:
        assert np.count_nonzero(X[valid][:, 2] < 0) > 0


@pytest.mark.parametrize("sample_id", EUCM_IDS)
def test_eucm_unprojection_matches_pycolmap(sample_id):
    cam = SAMPLES[sample_id].camera()
    pixels = _image_grid(cam)
    rays, valid = cam.unproject(pixels)
    colmap_rays = _colmap_eucm(cam).cam_ray_from_img(pixels + COLMAP_PIXEL_CENTRE)
    # pycolmap's inverse returns no ray (NaN) for rays behind the image plane.
    front = valid & (rays[:, 2] > 0)
    assert front.sum() > 100
    np.testing.assert_allclose(rays[front], colmap_rays[front], rtol=0, atol=CLOSED_FORM_RAY)


# --- EUCM and Double Sphere by hand ----------------------------------------------

def _eucm_eq11(params, X):
    """Eq. 11: rho = sqrt(beta (x^2 + y^2) + z^2), m = (x, y) / (alpha rho + (1 - alpha) z), p = K m."""
    fu, fv, u0, v0, alpha, beta = params
    x, y, z = X[:, 0], X[:, 1], X[:, 2]
    rho = np.sqrt(beta * (x * x + y * y) + z * z)
    d = alpha * rho + (1 - alpha) * z
    return np.stack([fu * x / d + u0, fv * y / d + v0], axis=-1)


def _eucm_eq37(params, uv):
    """Eq. 31 and 37: (mx, my, z) on the projection surface, then normalised."""
    fu, fv, u0, v0, alpha, beta = params
    mx, my = (uv[:, 0] - u0) / fu, (uv[:, 1] - v0) / fv
    r2 = mx * mx + my * my
    z = (1 - alpha * alpha * beta * r2) / (alpha * np.sqrt(1 - (2 * alpha - 1) * beta * r2) + 1 - alpha)
    p = np.stack([mx, my, z], axis=-1)
    return p / np.linalg.norm(p, axis=1, keepdims=True)


@pytest.mark.parametrize("sample_id", EUCM_IDS)
def test_eucm_matches_eq11_by_hand(sample_id):
    cam = SAMPLES[sample_id].camera()
    X = sphere_directions(N)
    uv, valid = cam.project(X)
    np.testing.assert_allclose(uv[valid], _eucm_eq11(cam.params, X[valid]), rtol=CLOSED_FORM_RTOL, atol=CLOSED_FORM_PX)


@pytest.mark.parametrize("sample_id", EUCM_IDS)
def test_eucm_matches_eq37_by_hand(sample_id):
    cam = SAMPLES[sample_id].camera()
    pixels = _image_grid(cam)
    rays, valid = cam.unproject(pixels)
    assert valid.any()
    np.testing.assert_allclose(rays[valid], _eucm_eq37(cam.params, pixels[valid]), rtol=0, atol=CLOSED_FORM_RAY)


def _ds_project(params, X):
    """DS paper (Usenko, Demmel, Cremers 2018), projection:
    d1 = |X|, d2 = |(x, y, xi d1 + z)|, m = (x, y) / (alpha d2 + (1 - alpha)(xi d1 + z))."""
    fu, fv, u0, v0, xi, alpha = params
    x, y, z = X[:, 0], X[:, 1], X[:, 2]
    d1 = np.sqrt(x * x + y * y + z * z)
    zeta = xi * d1 + z
    d2 = np.sqrt(x * x + y * y + zeta * zeta)
    den = alpha * d2 + (1 - alpha) * zeta
    return np.stack([fu * x / den + u0, fv * y / den + v0], axis=-1)


def _ds_unproject(params, uv):
    """DS paper, unprojection: r^2 = mx^2 + my^2,
    mz = (1 - alpha^2 r^2) / (alpha sqrt(1 - (2 alpha - 1) r^2) + 1 - alpha),
    ray = (mz xi + sqrt(mz^2 + (1 - xi^2) r^2)) / (mz^2 + r^2) (mx, my, mz) - (0, 0, xi)."""
    fu, fv, u0, v0, xi, alpha = params
    mx, my = (uv[:, 0] - u0) / fu, (uv[:, 1] - v0) / fv
    r2 = mx * mx + my * my
    mz = (1 - alpha * alpha * r2) / (alpha * np.sqrt(1 - (2 * alpha - 1) * r2) + 1 - alpha)
    k = (mz * xi + np.sqrt(mz * mz + (1 - xi * xi) * r2)) / (mz * mz + r2)
    return np.stack([k * mx, k * my, k * mz - xi], axis=-1)


DS_IDS = [k for k in SAMPLES if SAMPLES[k].model == "ds"]


@pytest.mark.parametrize("sample_id", DS_IDS)
def test_double_sphere_projection_matches_its_paper(sample_id):
    cam = SAMPLES[sample_id].camera()
    X = sphere_directions(N)
    uv, valid = cam.project(X)
    assert np.count_nonzero(X[valid][:, 2] < 0) > 0
    np.testing.assert_allclose(uv[valid], _ds_project(cam.params, X[valid]), rtol=0, atol=CLOSED_FORM_PX)


@pytest.mark.parametrize("sample_id", DS_IDS)
def test_double_sphere_unprojection_matches_its_paper(sample_id):
    cam = SAMPLES[sample_id].camera()
    pixels = _image_grid(cam)
    rays, valid = cam.unproject(pixels)
    assert valid.any()
    np.testing.assert_allclose(rays[valid], _ds_unproject(cam.params, pixels[valid]), rtol=0,
                               atol=CLOSED_FORM_RAY)


# --- UCM as EUCM (beta = 1) --------------------------------------------------

@pytest.mark.parametrize("alpha", [0.0, 0.3, 0.5, 0.6, 0.9])
def test_eucm_with_beta_1_is_ucm(alpha):
    # Eq. 11 with beta = 1 is eq. 6 with xi = alpha / (1 - alpha) after
    # dividing the denominator by 1 - alpha: f_ucm = f_eucm / (1 - alpha).
    eucm = conica.EUCM(fu=300.0, fv=310.0, u0=320.0, v0=240.0, alpha=alpha, beta=1.0, size=(640, 480))
    ucm = conica.UCM(fu=300.0 / (1 - alpha), fv=310.0 / (1 - alpha), u0=320.0, v0=240.0,
                     xi=alpha / (1 - alpha), size=(640, 480))
    X = sphere_directions(N)
    uv_e, valid_e = eucm.project(X)
    uv_u, valid_u = ucm.project(X)
    xi = alpha / (1 - alpha)
    limit = math.acos(-1 / xi if xi > 1 else -xi)  # eq. 6: cos(theta) > -xi, fold at -1 / xi for xi > 1
    interior = np.abs(ray_angle(X) - limit) > 1e-6  # the two round differently right at the boundary
    assert np.array_equal(valid_e[interior], valid_u[interior])
    np.testing.assert_allclose(uv_e[valid_e & valid_u], uv_u[valid_e & valid_u], rtol=1e-12, atol=1e-9)
    rays_e, ok_e = eucm.unproject(_image_grid(eucm))
    rays_u, ok_u = ucm.unproject(_image_grid(ucm))
    assert np.array_equal(ok_e, ok_u)
    np.testing.assert_allclose(rays_e[ok_e], rays_u[ok_e], rtol=0, atol=1e-12)


@pytest.mark.parametrize("xi", [0.0, 0.936087907397598, 1.0, 1.6])
def test_from_ucm_converts_exactly(xi):
    ucm = conica.UCM(fu=384.8, fv=386.7, u0=632.0, v0=432.7, xi=xi, size=(1280, 960))
    eucm = conica.eucm.from_ucm(ucm)
    assert eucm.model == "eucm" and eucm.size == ucm.size
    np.testing.assert_allclose(eucm.params, [384.8 / (1 + xi), 386.7 / (1 + xi), 632.0, 432.7, xi / (1 + xi), 1.0],
                               rtol=1e-15, atol=0)
    X = sphere_directions(N)
    uv_u, valid_u = ucm.project(X)
    uv_e, valid_e = eucm.project(X)
    both = valid_u & valid_e
    assert both.sum() > 0.9 * valid_u.sum()
    np.testing.assert_allclose(uv_e[both], uv_u[both], rtol=1e-12, atol=1e-9)


# --- OpenCV: fisheye (KB4), pinhole (rational), omnidir (UCM, UCM-D) -----------

KB4_IDS = [k for k in SAMPLES if SAMPLES[k].model == "kb4"]
NO_MOTION = (np.zeros(3), np.zeros(3))  # rvec, tvec: the points are in the camera frame


@pytest.mark.parametrize("sample_id", KB4_IDS)
def test_kb4_projection_matches_opencv_fisheye(sample_id):
    cam = SAMPLES[sample_id].camera()
    X = sphere_directions(N)
    X = X[X[:, 2] > 0]  # cv2.fisheye works on x / z: rays in front only
    uv, valid = cam.project(X)
    assert valid.all()
    cv_uv, _ = cv2.fisheye.projectPoints(X.reshape(-1, 1, 3), *NO_MOTION, _K(cam), cam.params[4:8])
    np.testing.assert_allclose(uv, cv_uv.reshape(-1, 2), rtol=0, atol=CLOSED_FORM_PX)


@pytest.mark.parametrize("sample_id", KB4_IDS)
def test_kb4_unprojection_matches_opencv_fisheye(sample_id):
    cam = SAMPLES[sample_id].camera()
    pixels = _image_grid(cam)
    rays, valid = cam.unproject(pixels)
    front = valid & (ray_angle(rays) < math.radians(80))  # x / z, finite and well conditioned
    assert front.sum() > 100
    cv_m = cv2.fisheye.undistortPoints(pixels[front].reshape(-1, 1, 2), _K(cam), cam.params[4:8],
                                       criteria=CONVERGE).reshape(-1, 2)
    np.testing.assert_allclose(_perspective(rays[front]), cv_m, rtol=0, atol=ITERATIVE_NORMALISED)


PINHOLE_IDS = [k for k in SAMPLES if SAMPLES[k].model == "pinhole"]


@pytest.mark.parametrize("sample_id", PINHOLE_IDS)
def test_pinhole_projection_matches_opencv(sample_id):
    cam = SAMPLES[sample_id].camera()
    X = sphere_directions(N)
    uv, valid = cam.project(X)
    assert valid.sum() > 100
    # distCoeffs in OpenCV's order k1 k2 p1 p2 k3 k4 k5 k6, which is conica's params[4:12].
    cv_uv, _ = cv2.projectPoints(X[valid].reshape(-1, 1, 3), *NO_MOTION, _K(cam), cam.params[4:12])
    cv_uv = cv_uv.reshape(-1, 2)
    scale = 1 + np.linalg.norm(cv_uv - cam.params[2:4], axis=1)  # near 90 deg pixels reach 1e5 px
    assert (np.linalg.norm(uv[valid] - cv_uv, axis=1) <= CLOSED_FORM_PX * scale).all()


def _cv_project_pinhole(camera: conica.CameraModel, m: np.ndarray) -> np.ndarray:
    X = np.concatenate([m, np.ones((len(m), 1))], axis=1)
    uv, _ = cv2.projectPoints(X.reshape(-1, 1, 3), *NO_MOTION, _K(camera), camera.params[4:12])
    return uv.reshape(-1, 2)


@pytest.mark.parametrize("sample_id", PINHOLE_IDS)
def test_pinhole_unprojection_matches_opencv(sample_id):
    cam = SAMPLES[sample_id].camera()
    pixels = _image_grid(cam)
    rays, valid = cam.unproject(pixels)  # pinhole-barrel folds inside the image corners
    assert valid.sum() > 100
    cv_m = cv2.undistortPoints(pixels[valid].reshape(-1, 1, 2), _K(cam), cam.params[4:12],
                               criteria=CONVERGE).reshape(-1, 2)
    # OpenCV's fixed-point iteration crawls near a fold (200 steps leave 1e-4 px
    # there): compare where its answer reprojects onto its pixel.
    converged = np.linalg.norm(_cv_project_pinhole(cam, cv_m) - pixels[valid], axis=1) <= CLOSED_FORM_PX
    assert converged.mean() > 0.95
    np.testing.assert_allclose(_perspective(rays[valid])[converged], cv_m[converged], rtol=0,
                               atol=ITERATIVE_NORMALISED)


@pytest.mark.parametrize("sample_id", PINHOLE_IDS)
def test_pinhole_unprojection_reprojects_by_opencv(sample_id):
    cam = SAMPLES[sample_id].camera()
    pixels = _image_grid(cam)
    rays, valid = cam.unproject(pixels)
    back = _cv_project_pinhole(cam, _perspective(rays[valid]))
    np.testing.assert_allclose(back, pixels[valid], rtol=0, atol=CLOSED_FORM_PX)


def _omnidir_D(camera: conica.CameraModel) -> np.ndarray:
    """OpenCV omnidir's D = (k1, k2, p1, p2); conica's ucmd k4, k5 are p1, p2 (k3 must be 0)."""
    if camera.model == "ucm":
        return np.zeros((1, 4))
    _, _, _, _, _, k1, k2, k3, k4, k5 = camera.params
    assert k3 == 0, "OpenCV omnidir has no k3"
    return np.array([[k1, k2, k4, k5]])


OMNIDIR_IDS = [k for k in SAMPLES if SAMPLES[k].model == "ucm" or (SAMPLES[k].model == "ucmd"
                                                                     and SAMPLES[k].params["k3"] == 0)]


@pytest.mark.parametrize("sample_id", OMNIDIR_IDS)
def test_ucm_projection_matches_opencv_omnidir(sample_id):
    cam = SAMPLES[sample_id].camera()
    X = sphere_directions(N)
    uv, valid = cam.project(X)
    xi = cam.params[4]
    cv_uv, _ = cv2.omnidir.projectPoints(X[valid].reshape(1, -1, 3), *NO_MOTION, _K(cam), xi, _omnidir_D(cam))
    np.testing.assert_allclose(uv[valid], cv_uv.reshape(-1, 2), rtol=0, atol=CLOSED_FORM_PX)
    if SAMPLES[sample_id].past_90:
        assert np.count_nonzero(X[valid][:, 2] < 0) > 0


@pytest.mark.parametrize("sample_id", OMNIDIR_IDS)
def test_ucm_unprojection_matches_opencv_omnidir(sample_id):
    cam = SAMPLES[sample_id].camera()
    pixels = _image_grid(cam)
    rays, valid = cam.unproject(pixels)
    # omnidir.undistortPoints lifts to the sphere and, with R = I, returns x / z.
    front = valid & (ray_angle(rays) < math.radians(80))
    assert front.sum() > 100
    cv_m = cv2.omnidir.undistortPoints(pixels[front].reshape(1, -1, 2), _K(cam), _omnidir_D(cam),
                                       np.array([cam.params[4]]), np.eye(3)).reshape(-1, 2)
    np.testing.assert_allclose(_perspective(rays[front]), cv_m, rtol=0, atol=ITERATIVE_NORMALISED)
