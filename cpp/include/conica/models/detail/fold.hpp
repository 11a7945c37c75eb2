// conica/models/detail/fold.hpp — where a radial mapping stops being
// monotonic. A distortion polynomial r -> r D(r) (or theta -> theta_d) that
// turns back maps two rays to one pixel; the valid region of such a model ends
// at the first zero of its derivative. This finds that zero once per
// parameter set (not per point), on double values.
#pragma once

#include <cmath>
#include <limits>

namespace conica::detail {

/// The first x in (lo, hi] with f(x) <= 0, given f(lo) > 0; +inf if none.
/// Scans `steps` samples (geometrically spaced when `geometric`), then bisects
/// the bracketing interval to double precision.
template <typename F>
double first_nonpositive(F&& f, double lo, double hi, int steps, bool geometric) {
  double prev = lo;
  for (int i = 1; i <= steps; ++i) {
    const double t = static_cast<double>(i) / steps;
    const double x = geometric ? lo * std::pow(hi / lo, t) : lo + (hi - lo) * t;
    if (!(f(x) > 0.0)) {
      double a = prev, b = x;  // f(a) > 0 >= f(b)
      for (int k = 0; k < 200 && b - a > 4 * std::numeric_limits<double>::epsilon() * b; ++k) {
        const double mid = 0.5 * (a + b);
        (f(mid) > 0.0 ? a : b) = mid;
      }
      return a;
    }
    prev = x;
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace conica::detail
