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

/// solve_increasing's iteration cap.
inline constexpr int kSolveIncreasingMaxIterations = 200;
/// solve_increasing takes plain Newton steps while |f - target| < this times
/// target: there f is within a factor 2 of its root value, where Newton is
/// already quadratic.
inline constexpr double kSolveIncreasingPlainStepResidual = 0.5;

/// Solves f(x) = target > 0 for x in (lo, hi), where f is increasing and
/// positive on (lo, hi] and f(lo) <= target <= f(hi), from the first guess
/// `root`, and leaves the solution in `root`. `f_and_df(x, f, df)` evaluates
/// f and f'. Returns false if |f(root) - target| <= tol is not reached.
///
/// Each step is Newton's method in x (a polynomial and its derivative: cheap,
/// and quadratic once f is nearly linear over the step, as it is over an
/// image) while the residual is below half the target and shrinking. Far
/// from the root, where a distortion polynomial is a power law and a plain
/// step shrinks an overshoot by only 1 - 1/degree, the step is Newton's on
/// log f against log x instead (exact for a power law: a far-field pinhole
/// ray converges in a few steps, not hundreds). Either step is kept inside
/// the shrinking bracket by bisection. Every iterate lies inside the open
/// bracket (a guess outside it, or on one of its ends, starts from its middle
/// instead), so that the solution also lies in an open valid region such as
/// kb4's theta < theta_max.
template <typename F>
bool solve_increasing(F&& f_and_df, double target, double lo, double hi, double tol, double& root) {
  double x = root;
  if (!(x > lo && x < hi)) x = lo > 0 ? std::sqrt(lo * hi) : 0.5 * hi;
  double f, df, previous_error = std::numeric_limits<double>::infinity();
  for (int it = 0; it < kSolveIncreasingMaxIterations; ++it) {
    f_and_df(x, f, df);
    const double residual = f - target, error = std::abs(residual);
    if (error <= tol) {
      root = x;
      return true;
    }
    (residual > 0 ? hi : lo) = x;
    const bool plain = error < kSolveIncreasingPlainStepResidual * target && error < previous_error;
    previous_error = error;
    // Log space: Newton on log f(e^u) = log target, u <- u - log(f / target) / (x f' / f).
    const double next = plain ? x - residual / df : x * std::exp(-std::log(f / target) * f / (x * df));
    if (next > lo && next < hi) {
      x = next;
    } else {
      x = lo > 0 ? std::sqrt(lo * hi) : 0.5 * hi;  // bisect, geometrically where possible
    }
    if (hi - lo <= 4 * std::numeric_limits<double>::epsilon() * hi) break;
  }
  f_and_df(x, f, df);
  root = x;
  return std::abs(f - target) <= tol;
}

}  // namespace conica::detail
