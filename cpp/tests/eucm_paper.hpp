// cpp/tests/eucm_paper.hpp — EUCM's validity and projection curve written
// out from the paper (Khomutenko et al. 2016, section III), independently of
// conica/models/eucm.hpp and conica/analysis/eucm_surface.hpp, so that the
// tests compare the code with the paper rather than with itself.
#pragma once

#include <cmath>
#include <limits>

#include "test_support.hpp"

namespace conica_test {

/// How far (radians) either side of the boundary angle the flag is checked.
/// The margin of the condition grows linearly with the distance from the
/// boundary, except at alpha = 0.5, where the boundary is the backward axis
/// and eta ~ beta delta^2 / 4: 1e-6 keeps that 1e-13, far above rounding.
inline constexpr double kBoundarySide = 1e-6;

struct EucmShape {
  double alpha, beta;
};
inline EucmShape eucm_shape_of(const Sample& s) { return {s.params[4], s.params[5]}; }

/// eta(X) of eq. 20.
inline double paper_eta(const EucmShape& e, const Vec3d& X) {
  return e.alpha * std::sqrt(e.beta * (X.x() * X.x() + X.y() * X.y()) + X.z() * X.z()) + (1 - e.alpha) * X.z();
}

/// The validity condition of section III-C: eta > 0 and, for alpha > 0.5,
/// z / eta >= (alpha - 1) / (2 alpha - 1).
inline bool paper_valid(const EucmShape& e, const Vec3d& X) {
  const double eta = paper_eta(e, X);
  if (!(eta > 0)) return false;
  return e.alpha <= 0.5 || X.z() / eta >= (e.alpha - 1) / (2 * e.alpha - 1);
}

/// The angle from the optical axis where validity ends. For alpha > 0.5 the
/// widest point of the ellipse (eq. 25 with dr/dz = 0):
///   z_w = -(1 - alpha) / (2 alpha - 1),  r_w^2 = 1 / ((2 alpha - 1) beta)  (eq. 39);
/// for alpha < 0.5 the asymptote of the hyperbola, eta = 0, where
///   alpha^2 beta r^2 = (1 - 2 alpha) z^2 with z < 0;
/// at alpha = 0.5 the parabola (eq. 26) opens backwards and only theta = pi is lost.
inline double paper_boundary_angle(const EucmShape& e) {
  if (e.alpha > 0.5) {
    return std::atan2(1 / std::sqrt((2 * e.alpha - 1) * e.beta), -(1 - e.alpha) / (2 * e.alpha - 1));
  }
  return std::atan2(std::sqrt(1 - 2 * e.alpha), -e.alpha * std::sqrt(e.beta));
}

/// The largest normalised radius that unprojects: eq. 38-39.
inline double paper_max_unproject_radius(const EucmShape& e) {
  if (e.alpha <= 0.5) return std::numeric_limits<double>::infinity();
  return 1 / std::sqrt((2 * e.alpha - 1) * e.beta);
}

/// The left side minus the right of the projection curve, eq. 25:
///   alpha^2 beta r^2 + (2 alpha - 1) z^2 + 2 (1 - alpha) z - 1.
inline double paper_curve_residual(const EucmShape& e, double r, double z) {
  return e.alpha * e.alpha * e.beta * r * r + (2 * e.alpha - 1) * z * z + 2 * (1 - e.alpha) * z - 1;
}

}  // namespace conica_test
