// cpp/tests/jacobian_points.hpp — where the Jacobians are checked: on and
// next to the optical axis (both sides of KB4's series switch at 1e-2),
// seeded points inside the valid region, and points just inside its boundary.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "test_support.hpp"

namespace conica_test {

/// How far inside the validity boundary the "near the boundary" points lie
/// (radians along their meridian): close enough that the fold's curvature
/// dominates, far enough that a difference stencil stays inside.
inline constexpr double kBoundaryMargin = 1e-2;

/// KB4 switches to Taylor series below r / z = 1e-2 (projection) and
/// theta = 1e-2 (unprojection); points straddle both by one part in 1e6.
inline constexpr double kSeriesSwitch = 1e-2;

struct JacobianPoint {
  Vec3d X;
  double theta, phi;  // the direction of X
  double margin;      // radians from the validity boundary along its meridian
};

template <typename Model>
std::vector<JacobianPoint> jacobian_points(const Model& cam) {
  constexpr int kInterior = 24, kNearBoundary = 8;
  std::mt19937_64 rng(kSeed + 2);
  std::uniform_real_distribution<double> unit(0.0, 1.0), depth(0.5, 5.0);
  std::vector<JacobianPoint> out;
  auto add = [&](double theta, double phi, double boundary) {
    out.push_back({meridian_point(theta, phi) * depth(rng), theta, phi, boundary - theta});
  };
  constexpr double kAxisPhi = 0.3;
  const double axis_boundary = boundary_angle(cam, kAxisPhi);
  for (double theta :
       {0.0, 0.5 * kSeriesSwitch, std::atan(kSeriesSwitch * (1 - 1e-6)), std::atan(kSeriesSwitch * (1 + 1e-6)),
        kSeriesSwitch * (1 - 1e-6), kSeriesSwitch * (1 + 1e-6), 2 * kSeriesSwitch}) {
    add(theta, kAxisPhi, axis_boundary);
  }
  for (int i = 0; i < kInterior; ++i) {
    const double phi = 2 * kPi * unit(rng), boundary = boundary_angle(cam, phi);
    // Uniform in solid angle over the cap theta <= boundary - kBoundaryMargin.
    const double cap = 1 - std::cos(boundary - kBoundaryMargin);
    add(std::acos(1 - unit(rng) * cap), phi, boundary);
  }
  for (int i = 0; i < kNearBoundary; ++i) {
    const double phi = 2 * kPi * (i + 0.5) / kNearBoundary, boundary = boundary_angle(cam, phi);
    add(boundary - kBoundaryMargin, phi, boundary);
  }
  return out;
}

/// Compares a Jacobian with a reference column by column: column j may differ
/// by `relative` times its own size plus `floor[j]` (the reference's own
/// noise). Returns the worst ratio error / allowed (<= 1 passes; NaN if
/// either matrix has a NaN).
template <typename A, typename B>
double worst_column_ratio(const A& analytic, const B& reference, double relative, const Eigen::VectorXd& floor) {
  if (analytic.hasNaN() || reference.hasNaN() || floor.hasNaN()) return kNaN;
  double worst = 0;
  for (int j = 0; j < analytic.cols(); ++j) {
    const double error = (analytic.col(j) - reference.col(j)).cwiseAbs().maxCoeff();
    const double allowed = relative * reference.col(j).cwiseAbs().maxCoeff() + floor[j];
    if (error > 0) worst = std::max(worst, error / allowed);
  }
  return worst;
}

/// Records a failure at `where` unless worst_column_ratio(...) <= 1.
template <typename A, typename B>
void compare_jacobians(const A& analytic, const B& reference, double relative, const Eigen::VectorXd& floor,
                       const std::string& where, Failures& failures) {
  const double ratio = worst_column_ratio(analytic, reference, relative, floor);
  if (!(ratio <= 1)) {
    failures.add(where, " error/allowed=", ratio, "\n      analytic =", analytic.format(kOneLine),
                 "\n      reference=", reference.format(kOneLine));
  }
}

}  // namespace conica_test
