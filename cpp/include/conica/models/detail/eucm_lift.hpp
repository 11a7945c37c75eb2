// conica/models/detail/eucm_lift.hpp — the closed-form inverse of the EUCM
// projection surface, shared by EUCM (eq. 37) and Double Sphere (whose inner
// surface is EUCM's with beta = 1).
#pragma once

#include <cmath>

#include "conica/types.hpp"

namespace conica::detail {

/// z on the projection surface above the normalised radius^2 r2 (eq. 37),
///   z = (1 - alpha^2 beta r^2) / (alpha sqrt(1 - (2 alpha - 1) beta r^2) + 1 - alpha),
/// the form that stays finite at alpha = 0.5 (eq. 35). Returns false where
/// eq. 38 fails, i.e. r2 beyond the ellipse's widest point (eq. 39).
/// Writes dz/d(r2) when asked (infinite exactly on the eq. 39 boundary).
template <typename S>
bool eucm_lift_z(const S& alpha, const S& beta, const S& r2, S& z, S* dz_dr2) {
  using std::sqrt;
  const S disc = S(1) - (S(2) * alpha - S(1)) * beta * r2;  // eq. 38
  if (disc < S(0)) return false;
  const S root = sqrt(disc);
  const S num = S(1) - alpha * alpha * beta * r2;
  const S den = alpha * root + S(1) - alpha;
  // den = 0 only for alpha = 1 on the boundary, where z -> sqrt(disc) = 0.
  z = den > S(0) ? num / den : S(0);
  if (dz_dr2) {
    const S d_num = -alpha * alpha * beta;
    const S d_den = -alpha * (S(2) * alpha - S(1)) * beta / (S(2) * root);
    *dz_dr2 = (d_num * den - num * d_den) / (den * den);
  }
  return true;
}

}  // namespace conica::detail
