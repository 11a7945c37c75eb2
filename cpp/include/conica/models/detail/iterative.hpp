// conica/models/detail/iterative.hpp — what the models whose unprojection is
// iterative (ucmd, pinhole, kb4) share: the convergence target, and a 1-D
// solver for an increasing radial mapping.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

namespace conica::detail {

/// Iterative unprojection converges until the pixel residual is below this.
inline constexpr double kUnprojectTolerancePx = 1e-10;

/// kUnprojectTolerancePx in normalised-plane units for focal length f, never
/// below what double arithmetic can reach at magnitude `scale`.
inline double normalized_tolerance(double f, double scale) {
  return std::max(kUnprojectTolerancePx / f, 8 * std::numeric_limits<double>::epsilon() * (1 + scale));
}

/// Solves f(x) = target for x in [lo, hi], where f is increasing there and
/// f(lo) <= target <= f(hi), by Newton's method kept inside a shrinking
/// bisection bracket (so it converges from any start, quadratically near the
/// root). `f_and_df(x, f, df)` evaluates f and f'. Returns false if
/// |f(x) - target| <= tol is not reached.
template <typename F>
bool solve_increasing(F&& f_and_df, double target, double lo, double hi, double tol, double& x) {
  constexpr int kMaxIterations = 200;
  x = std::clamp(target, lo, hi);  // the identity is the natural first guess
  for (int it = 0; it < kMaxIterations; ++it) {
    double f, df;
    f_and_df(x, f, df);
    const double residual = f - target;
    if (std::abs(residual) <= tol) return true;
    (residual > 0 ? hi : lo) = x;
    const double next = x - residual / df;
    x = (next > lo && next < hi) ? next : 0.5 * (lo + hi);
    if (hi - lo <= 4 * std::numeric_limits<double>::epsilon() * hi) break;
  }
  double f, df;
  f_and_df(x, f, df);
  return std::abs(f - target) <= tol;
}

}  // namespace conica::detail
