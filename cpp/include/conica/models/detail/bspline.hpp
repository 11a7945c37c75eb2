// conica/models/detail/bspline.hpp — a uniform cubic B-spline surface over a
// square, the correction field of the splined models (models/eucm_spline.hpp).
//
// A grid of G x G control values c[i][j] spans the square [-R, R]^2 of the
// plane (s_x, s_y). The grid coordinate of s along one axis is
//
//   t = (s / R + 1) (G - 3) / 2   in [0, G - 3] on the square,
//
// its segment k = min(floor(t), G - 4) and u = t - k in [0, 1]; the surface is
//
//   f(s) = sum_{a, b = 0..3} B_a(u_x) B_b(u_y) c[k_x + a][k_y + b],
//
// with the uniform cubic basis B_0 = (1 - u)^3 / 6, B_1 = (3 u^3 - 6 u^2 + 4) / 6,
// B_2 = (-3 u^3 + 3 u^2 + 3 u + 1) / 6, B_3 = u^3 / 6 (de Boor, "A Practical
// Guide to Splines", uniform knots): twice continuously differentiable, and
// each point depends on 16 control values. Outside the square t is clamped to
// it (the field's edge value continues), so that f is defined everywhere; the
// models limit validity to the square's inscribed disc themselves.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "conica/types.hpp"

namespace conica::detail {

/// The four basis values B_0..B_3 at u and their derivatives d B / d u.
template <typename S>
struct CubicBasis {
  std::array<S, 4> value, slope;
};

template <typename S>
CubicBasis<S> cubic_basis(const S& u) {
  const S one_minus = S(1) - u, u2 = u * u, u3 = u2 * u;
  CubicBasis<S> b;
  b.value = {one_minus * one_minus * one_minus / S(6), (S(3) * u3 - S(6) * u2 + S(4)) / S(6),
             (S(-3) * u3 + S(3) * u2 + S(3) * u + S(1)) / S(6), u3 / S(6)};
  b.slope = {-one_minus * one_minus / S(2), (S(3) * u2 - S(4) * u) / S(2), (S(-3) * u2 + S(2) * u + S(1)) / S(2),
             u2 / S(2)};
  return b;
}

/// Where s falls on one axis of a grid of G control values over [-R, R]:
/// the first of its four control values, the basis there, and dt/ds and
/// dt/dR (zero where s is clamped to the square).
template <typename S, int G>
struct AxisSpan {
  int first = 0;
  CubicBasis<S> basis;
  S dt_ds, dt_dR;
};

template <int G, typename S>
AxisSpan<S, G> axis_span(const S& s, const S& R) {
  static_assert(G >= 4, "a cubic B-spline needs at least 4 control values per axis");
  constexpr double kSegments = G - 3;
  S t = (s / R + S(1)) * S(kSegments / 2);
  AxisSpan<S, G> span;
  span.dt_ds = S(kSegments / 2) / R;
  span.dt_dR = -s / R * span.dt_ds;
  const double t0 = scalar_part(t);
  if (!(t0 > 0.0)) {  // left of the square (or NaN): its edge
    t = S(0);
    span.dt_ds = span.dt_dR = S(0);
  } else if (t0 > kSegments) {
    t = S(kSegments);
    span.dt_ds = span.dt_dR = S(0);
  }
  span.first = std::min(static_cast<int>(std::floor(scalar_part(t))), G - 4);
  span.basis = cubic_basis<S>(t - S(span.first));
  return span;
}

}  // namespace conica::detail
