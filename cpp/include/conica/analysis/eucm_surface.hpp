// conica/analysis/eucm_surface.hpp — the projection surface of EUCM and what
// follows from it (paper section III-A to III-C), and the exact map from UCM.
//
// The projection curve eta_hat(r, z) = 1 is the conic (eq. 25)
//   alpha^2 beta r^2 + (2 alpha - 1) z^2 + 2 (1 - alpha) z = 1
// through (r, z) = (0, 1): a hyperbola for alpha < 0.5, the parabola
// z = 1 - beta r^2 / 4 at alpha = 0.5 (eq. 26), an ellipse for alpha > 0.5.
#pragma once

#include <cmath>
#include <limits>

#include "conica/models/eucm.hpp"
#include "conica/models/ucm.hpp"

namespace conica {

enum class ConicType { kHyperbola, kParabola, kEllipse };

/// The conic of the projection curve, from the sign of the z^2 coefficient
/// 2 alpha - 1 of eq. 25.
inline ConicType eucm_conic_type(double alpha) {
  if (alpha < 0.5) return ConicType::kHyperbola;
  if (alpha > 0.5) return ConicType::kEllipse;
  return ConicType::kParabola;
}

inline const char* to_string(ConicType t) {
  switch (t) {
    case ConicType::kHyperbola:
      return "hyperbola";
    case ConicType::kParabola:
      return "parabola";
    case ConicType::kEllipse:
      return "ellipse";
  }
  return "";
}

/// The largest angle from the optical axis (radians) of a ray that EUCM
/// projects validly. For alpha <= 0.5 the limit is the asymptote eta = 0 of
/// the hyperbola, alpha^2 beta r^2 = (1 - 2 alpha) z^2 with z < 0; for
/// alpha > 0.5 it is the widest point of the ellipse,
/// (r, z) = (1 / sqrt((2 alpha - 1) beta), -(1 - alpha) / (2 alpha - 1)) (eq. 39).
inline double eucm_max_ray_angle(double alpha, double beta) {
  if (alpha == 0.5) return kPi;
  if (alpha < 0.5) return kPi / 2 + std::atan(alpha * std::sqrt(beta / (1 - 2 * alpha)));
  return kPi / 2 + std::atan((1 - alpha) * std::sqrt(beta / (2 * alpha - 1)));
}

/// The largest radius on the normalised plane that unprojects (eq. 39):
/// 1 / sqrt((2 alpha - 1) beta) for alpha > 0.5, +inf otherwise.
inline double eucm_max_unproject_radius(double alpha, double beta) {
  if (alpha <= 0.5) return std::numeric_limits<double>::infinity();
  return 1 / std::sqrt((2 * alpha - 1) * beta);
}

/// The point (r, z) of the projection curve on the ray at angle theta from the
/// optical axis: X / eta(X) for X = (sin theta, 0, cos theta) (eq. 18-19).
/// NaN where the ray does not project.
inline void eucm_projection_curve_point(double alpha, double beta, double theta, double& r, double& z) {
  typename EUCM<double>::Params p;
  p << 1, 1, 0, 0, alpha, beta;
  const EUCM<double> cam(p);
  const Vec3<double> X(std::sin(theta), 0, std::cos(theta));
  if (!cam.valid(X)) {
    r = z = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  const double eta = cam.eta(X);
  r = X[0] / eta;
  z = X[2] / eta;
}

/// The EUCM equal to a UCM: beta = 1, alpha = xi / (1 + xi),
/// f_eucm = f_ucm / (1 + xi), same principal point (ARCHITECTURE.md; exact).
inline EUCM<double>::Params eucm_from_ucm(const UCM<double>::Params& ucm) {
  const double xi = ucm[4], s = 1 / (1 + xi);
  EUCM<double>::Params out;
  out << ucm[0] * s, ucm[1] * s, ucm[2], ucm[3], xi * s, 1.0;
  return out;
}

}  // namespace conica
