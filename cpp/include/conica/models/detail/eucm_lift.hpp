// conica/models/detail/eucm_lift.hpp — the closed-form inverse of the EUCM
// projection surface, shared by EUCM (eq. 37) and Double Sphere (whose inner
// surface is EUCM's with beta = 1).
#pragma once

#include <cmath>

#include "conica/types.hpp"

namespace conica::detail {

/// The two halves of eq. 37, z = num / den, above the normalised radius^2 r2:
///   num = 1 - alpha^2 beta r^2,  den = alpha sqrt(1 - (2 alpha - 1) beta r^2) + 1 - alpha,
/// the form that stays finite at alpha = 0.5 (eq. 35). `valid` is false where
/// eq. 38 fails, i.e. r2 beyond the ellipse's widest point (eq. 39).
/// den >= 0, and den = 0 only for alpha = 1 on that boundary.
template <typename S>
struct EucmSurfacePoint {
  bool valid;
  S num, den, root;  // root = sqrt(1 - (2 alpha - 1) beta r^2)
};

template <typename S>
EucmSurfacePoint<S> eucm_surface(const S& alpha, const S& beta, const S& r2) {
  using std::sqrt;
  const S disc = S(1) - (S(2) * alpha - S(1)) * beta * r2;  // eq. 38
  // Written to fail for a NaN or infinite r2 too (docs/conventions.md, non-finite input).
  if (!(disc >= S(0) && is_finite(r2))) return {false, S(0), S(0), S(0)};
  const S root = sqrt(disc);
  return {true, S(1) - alpha * alpha * beta * r2, alpha * root + S(1) - alpha, root};
}

/// z = num / den (eq. 37) of a valid surface point; den = 0 only for alpha = 1
/// on the boundary, where z -> sqrt(disc) = 0.
template <typename S>
S eucm_z(const EucmSurfacePoint<S>& p) {
  return p.den > S(0) ? p.num / p.den : S(0);
}

/// dz/d(r2) of eq. 37 at a valid surface point (infinite exactly on the
/// eq. 39 boundary).
template <typename S>
S eucm_dz_dr2(const S& alpha, const S& beta, const EucmSurfacePoint<S>& p) {
  const S d_num = -alpha * alpha * beta;
  const S d_den = -alpha * (S(2) * alpha - S(1)) * beta / (S(2) * p.root);
  return (d_num * p.den - p.num * d_den) / (p.den * p.den);
}

/// z on the projection surface above r2 (eq. 37) and, when asked, dz/d(r2).
/// Returns false where eq. 38 fails.
template <typename S>
bool eucm_lift_z(const S& alpha, const S& beta, const S& r2, S& z, S* dz_dr2) {
  const EucmSurfacePoint<S> p = eucm_surface(alpha, beta, r2);
  if (!p.valid) return false;
  z = eucm_z(p);
  if (dz_dr2) *dz_dr2 = eucm_dz_dr2(alpha, beta, p);
  return true;
}

}  // namespace conica::detail
