"""EUCM's projection surface (paper section III-A to III-C): conic type, the
largest valid ray angle, the largest radius that unprojects (eq. 39) and the
projection curve (eq. 22, 25, 26). Expected values are worked out here from
the paper's equations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from sampling import direction

import conica

# (alpha, beta): Table I's five lenses, then edge cases (alpha in {0, 0.5, 1},
# beta 0.01, a strong hyperbola and a flat ellipse).
SHAPES = [(0.571, 1.18), (0.629, 1.02), (0.626, 1.03), (0.082, 5.50), (0.007, 46.2),
          (0.0, 1.0), (0.5, 1.3), (1.0, 1.5), (0.57, 0.01), (0.3, 0.01), (0.9, 0.01)]
ANGLE_TOL = 1e-9  # the numeric search bisects to ~1e-12 rad
# Near straight back eta = alpha rho + (1 - alpha) z cancels: at alpha = 0.5 a
# ray 1e-8 rad from -z has eta ~ beta r^2 / 4 ~ 1e-17, lost to rounding, so
# the numeric search of the parabola's limit (pi) stops about sqrt(eps) short.
PARABOLA_ANGLE_TOL = 4 * math.sqrt(np.finfo(float).eps)
EPS = np.finfo(float).eps
NEIGHBOUR = 1e-9  # relative distance of the points just inside / outside a boundary


def _camera(alpha, beta):
    return conica.EUCM(fu=400.0, fv=410.0, u0=320.0, v0=240.0, alpha=alpha, beta=beta, size=(640, 480))


def _max_ray_angle_by_hand(alpha, beta):
    """For alpha < 0.5 the valid rays end at the asymptote eta = 0 of the
    hyperbola: alpha^2 beta r^2 = (1 - 2 alpha) z^2, z < 0 (eq. 20). For
    alpha > 0.5 they end at the widest point of the ellipse, where the
    discriminant of eq. 33 vanishes: r^2 = 1 / ((2 alpha - 1) beta) (eq. 39)
    and z = -gamma / (alpha - gamma) = -(1 - alpha) / (2 alpha - 1). At 0.5
    the parabola (eq. 26) takes every ray but the one straight back."""
    if alpha == 0.5:
        return math.pi
    if alpha < 0.5:
        return math.pi - math.atan2(math.sqrt(1 - 2 * alpha), alpha * math.sqrt(beta))
    return math.atan2(1 / math.sqrt((2 * alpha - 1) * beta), -(1 - alpha) / (2 * alpha - 1))


@pytest.mark.parametrize("alpha,expected", [
    (0.0, "hyperbola"), (0.007, "hyperbola"), (0.4999, "hyperbola"), (0.5, "parabola"),
    (0.5001, "ellipse"), (0.629, "ellipse"), (1.0, "ellipse")])
def test_conic_type_from_the_sign_of_2_alpha_minus_1(alpha, expected):
    # Eq. 25: the z^2 coefficient alpha - gamma = 2 alpha - 1 is negative for a
    # hyperbola, zero for the parabola of eq. 26, positive for an ellipse.
    assert conica.eucm.conic_type(alpha) == expected


@pytest.mark.parametrize("alpha,beta", SHAPES)
def test_max_ray_angle_matches_the_paper(alpha, beta):
    assert conica.eucm.max_ray_angle(alpha, beta) == pytest.approx(_max_ray_angle_by_hand(alpha, beta),
                                                                   abs=ANGLE_TOL)


def test_max_ray_angle_of_the_worked_examples():
    # alpha = 0: eta = z, the pinhole's 90 deg. alpha = 1: the ellipse's
    # widest point is at z = 0, also 90 deg. alpha = 0.75, beta = 2: r = 1,
    # z = -0.5, so atan2(1, -0.5).
    assert conica.eucm.max_ray_angle(0.0, 1.0) == pytest.approx(math.pi / 2, abs=1e-15)
    assert conica.eucm.max_ray_angle(1.0, 1.5) == pytest.approx(math.pi / 2, abs=1e-15)
    assert conica.eucm.max_ray_angle(0.75, 2.0) == pytest.approx(math.atan2(1.0, -0.5), abs=1e-15)


@pytest.mark.parametrize("alpha,beta", SHAPES)
def test_max_ray_angle_matches_the_numeric_search(alpha, beta):
    tol = PARABOLA_ANGLE_TOL if alpha == 0.5 else ANGLE_TOL
    assert conica.max_ray_angle(_camera(alpha, beta)) == pytest.approx(conica.eucm.max_ray_angle(alpha, beta),
                                                                       abs=tol)


@pytest.mark.parametrize("alpha,beta", [s for s in SHAPES if s[0] != 0.5])
def test_validity_flips_at_max_ray_angle(alpha, beta):
    limit = _max_ray_angle_by_hand(alpha, beta)
    phi = np.linspace(0, 2 * np.pi, 8, endpoint=False)
    _, inside = _camera(alpha, beta).project(direction(limit * (1 - NEIGHBOUR), phi))
    _, outside = _camera(alpha, beta).project(direction(limit * (1 + NEIGHBOUR), phi))
    assert inside.all() and not outside.any()


def test_parabola_sees_everything_but_straight_back():
    _, valid = _camera(0.5, 1.3).project(direction([0.0, 1.0, 3.0, math.pi - 1e-6, math.pi], 0.0))
    assert valid.tolist() == [True, True, True, True, False]


def test_point_on_the_fold_is_valid_and_round_trips():
    # alpha = 0.75, beta = 2 puts the widest point of the ellipse at
    # (r, z) = (1, -0.5), exactly representable: eta = 0.75 sqrt(2 + 0.25)
    # - 0.125 = 1, so X = (1, 0, -0.5) is on the projection surface and on the
    # validity boundary z / eta = (alpha - 1) / (2 alpha - 1) = -0.5 (closed).
    # Its pixel is at radius 1 = eq. 39's limit, where eq. 38 is exactly 0.
    cam = conica.EUCM(fu=100.0, fv=100.0, u0=0.0, v0=0.0, alpha=0.75, beta=2.0, size=(10, 10))
    uv, valid = cam.project(np.array([1.0, 0.0, -0.5]))
    assert valid and uv.tolist() == [100.0, 0.0]
    ray, ok = cam.unproject(uv)
    assert ok
    np.testing.assert_allclose(ray, np.array([1.0, 0.0, -0.5]) / math.sqrt(1.25), rtol=0, atol=1e-15)


@pytest.mark.parametrize("alpha,beta", SHAPES)
def test_max_unproject_radius_is_eq39(alpha, beta):
    expected = 1 / math.sqrt((2 * alpha - 1) * beta) if alpha > 0.5 else math.inf
    assert conica.eucm.max_unproject_radius(alpha, beta) == pytest.approx(expected, rel=1e-15)


@pytest.mark.parametrize("alpha,beta", [s for s in SHAPES if s[0] > 0.5])
def test_pixels_just_inside_eq39_unproject_and_just_outside_do_not(alpha, beta):
    cam = _camera(alpha, beta)
    fu, fv, u0, v0 = cam.params[:4]
    r = 1 / math.sqrt((2 * alpha - 1) * beta)  # eq. 39, on the normalised plane
    phi = np.linspace(0, 2 * np.pi, 12, endpoint=False)

    def pixels(radius):
        return np.stack([u0 + fu * radius * np.cos(phi), v0 + fv * radius * np.sin(phi)], axis=-1)

    _, inside = cam.unproject(pixels(r * (1 - NEIGHBOUR)))
    rays, outside = cam.unproject(pixels(r * (1 + NEIGHBOUR)))
    assert inside.all() and not outside.any() and np.isnan(rays).all()


@pytest.mark.parametrize("alpha,beta", [s for s in SHAPES if s[0] <= 0.5])
def test_every_pixel_unprojects_when_alpha_at_most_half(alpha, beta):
    # Eq. 38 holds for every r when alpha - gamma <= 0.
    cam = _camera(alpha, beta)
    radii = np.geomspace(1e-3, 1e6, 50)
    _, valid = cam.unproject(np.stack([320.0 + 400.0 * radii, np.full_like(radii, 240.0)], axis=-1))
    assert valid.all()


THETA = np.linspace(0.0, math.pi, 721)


def _curve_tol(r, z, terms):
    """Rounding bound of an equation's residual at curve points (r, z): the
    point is X / eta for a unit ray, and eta = alpha rho + (1 - alpha) z
    cancels as the ray turns back, leaving a relative error ~ eps |(r, z)|
    (= eps / eta) in the point; ``terms`` is the size of the equation's terms."""
    return 16 * EPS * (1 + np.hypot(r, z)) * (1 + terms)


@pytest.mark.parametrize("alpha,beta", SHAPES)
def test_projection_curve_is_the_conic_of_eq25(alpha, beta):
    r, z = conica.eucm.projection_curve(alpha, beta, THETA)
    on = np.isfinite(r)
    assert on.sum() > 100
    r, z = r[on], z[on]
    residual = alpha ** 2 * beta * r ** 2 + (2 * alpha - 1) * z ** 2 + 2 * (1 - alpha) * z - 1
    assert (np.abs(residual) <= _curve_tol(r, z, alpha ** 2 * beta * r ** 2 + z ** 2 + 2 * np.abs(z))).all()
    # Eq. 22 before squaring, which rules out the other branch of the conic.
    rho = np.sqrt(beta * r ** 2 + z ** 2)
    unsquared = alpha * rho - (1 - (1 - alpha) * z)
    assert (np.abs(unsquared) <= _curve_tol(r, z, rho + np.abs(z))).all()


@pytest.mark.parametrize("alpha,beta", SHAPES)
def test_projection_curve_follows_the_rays(alpha, beta):
    r, z = conica.eucm.projection_curve(alpha, beta, THETA)
    on = np.isfinite(r)
    np.testing.assert_allclose(np.arctan2(r[on], z[on]), THETA[on], rtol=0, atol=1e-12)
    limit = _max_ray_angle_by_hand(alpha, beta)
    inside = THETA < limit - 1e-9
    outside = THETA > limit + 1e-9
    assert on[inside].all() and not on[outside].any()
    assert np.isnan(z[~on]).all()


@pytest.mark.parametrize("alpha,beta", SHAPES)
def test_projection_curve_passes_through_0_1(alpha, beta):
    r, z = conica.eucm.projection_curve(alpha, beta, np.array([0.0]))
    assert (r[0], z[0]) == (0.0, 1.0)


@pytest.mark.parametrize("beta", [0.5, 1.0, 1.5, 46.2])
def test_projection_curve_at_alpha_half_is_the_parabola_of_eq26(beta):
    r, z = conica.eucm.projection_curve(0.5, beta, THETA[:-1])  # straight back does not project
    assert np.isfinite(r).all()
    assert (np.abs(z - (1 - beta * r ** 2 / 4)) <= _curve_tol(r, z, np.abs(z) + beta * r ** 2 / 4)).all()


def test_projection_curve_keeps_the_shape_of_theta():
    theta = np.linspace(0, 1, 12).reshape(3, 4)
    r, z = conica.eucm.projection_curve(0.6, 1.1, theta)
    assert r.shape == z.shape == (3, 4)
