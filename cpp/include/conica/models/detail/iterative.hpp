// conica/models/detail/iterative.hpp — what the models whose unprojection is
// iterative (ucmd, pinhole, kb4) share: the convergence target, and a 1-D
// solver for an increasing radial mapping.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

namespace conica::detail {

/// Iterative unprojection converges until the pixel residual is below this.
inline constexpr double kUnprojectTolerancePx = 1e-10;

/// kUnprojectTolerancePx in normalised-plane units for focal length f, never
/// below what arithmetic in the scalar type S (its base type for Jets) can
/// reach at magnitude `scale`.
template <typename S>
double normalized_tolerance(double f, double scale) {
  using Base = std::conditional_t<std::is_floating_point_v<S>, S, double>;
  return std::max(kUnprojectTolerancePx / f, 8 * double(std::numeric_limits<Base>::epsilon()) * (1 + scale));
}

/// Solves f(x) = target > 0 for x in [lo, hi], where f is increasing and
/// positive on (lo, hi] and f(lo) <= target <= f(hi). Newton's method on
/// log f against log x (which a power law such as a distortion polynomial far
/// out makes nearly linear, so it converges in a few steps from any start),
/// kept inside a shrinking bracket by bisection. `f_and_df(x, f, df)`
/// evaluates f and f'. Returns false if |f(x) - target| <= tol is not reached.
template <typename F>
bool solve_increasing(F&& f_and_df, double target, double lo, double hi, double tol, double& x) {
  constexpr int kMaxIterations = 200;
  x = std::clamp(target, lo, hi);  // the identity is the natural first guess
  if (!(x > 0)) x = 0.5 * (lo + hi);
  double f, df;
  for (int it = 0; it < kMaxIterations; ++it) {
    f_and_df(x, f, df);
    const double residual = f - target;
    if (std::abs(residual) <= tol) return true;
    (residual > 0 ? hi : lo) = x;
    // Newton on log f(e^u) = log target: u <- u - log(f / target) / (x f' / f).
    const double next = x * std::exp(-std::log(f / target) * f / (x * df));
    if (next > lo && next < hi) {
      x = next;
    } else {
      x = lo > 0 ? std::sqrt(lo * hi) : 0.5 * hi;  // bisect, geometrically where possible
    }
    if (hi - lo <= 4 * std::numeric_limits<double>::epsilon() * hi) break;
  }
  f_and_df(x, f, df);
  return std::abs(f - target) <= tol;
}

}  // namespace conica::detail
