// conica/models/detail/small_angle.hpp — Taylor series for the models whose
// closed forms divide by a vanishing angle or radius near the optical axis
// (KB4's theta / r and sin(theta) / theta, FOV's atan2(c r, z) / r and
// sin(phi) / phi): there the closed forms lose digits to cancellation or are
// 0 / 0, and for ceres::Jet the sqrt of r^2 has no derivative on the axis.
// The series take the squared quantities only and are exact to double
// precision below kSmallAngle.
#pragma once

#include <cmath>

namespace conica::detail {

/// Below this ratio (r / z, or an angle in radians) the series replace the
/// closed forms: their first omitted terms are then ~1e-17 relative.
inline constexpr double kSmallAngle = 1e-2;

/// For r < kSmallAngle z with z > 0: g = atan(r / z) / r and (dg/dr) / r from
/// their Taylor series in t^2 = r^2 / z^2, where the closed forms atan(t) / t
/// and (t / (1 + t^2) - atan t) / t^3 lose digits:
///   atan(t)/t = 1 - t^2/3 + t^4/5 - t^6/7,
///   (t/(1+t^2) - atan t)/t^3 = -2/3 + 4t^2/5 - 6t^4/7 + 8t^6/9.
template <typename Scalar>
void atan_over_r_near_axis(const Scalar& r2, const Scalar& z, Scalar& g, Scalar& dg_dr_over_r) {
  const Scalar tt = r2 / (z * z), iz = Scalar(1) / z;
  g = iz * (Scalar(1) + tt * (Scalar(-1.0 / 3) + tt * (Scalar(1.0 / 5) + tt * Scalar(-1.0 / 7))));
  dg_dr_over_r =
      iz * iz * iz * (Scalar(-2.0 / 3) + tt * (Scalar(4.0 / 5) + tt * (Scalar(-6.0 / 7) + tt * Scalar(8.0 / 9))));
}

/// sin(theta) / theta, (d/dtheta (sin theta / theta)) / theta and cos(theta);
/// from t2 = theta^2 alone (Taylor series, exact to double for t2 well past
/// kSmallAngle^2) when `series` or below kSmallAngle, else from theta.
template <typename Scalar>
void sinc_cos(bool series, const Scalar& t2, const Scalar& theta, Scalar& sinc, Scalar& dsinc_over_theta,
              Scalar& cos_theta) {
  using std::cos;
  using std::sin;
  if (series || t2 < Scalar(kSmallAngle * kSmallAngle)) {
    sinc = Scalar(1) + t2 * (Scalar(-1.0 / 6) + t2 * (Scalar(1.0 / 120) + t2 * Scalar(-1.0 / 5040)));
    dsinc_over_theta =
        Scalar(-1.0 / 3) + t2 * (Scalar(1.0 / 30) + t2 * (Scalar(-1.0 / 840) + t2 * Scalar(1.0 / 45360)));
    cos_theta = Scalar(1) +
                t2 * (Scalar(-0.5) + t2 * (Scalar(1.0 / 24) + t2 * (Scalar(-1.0 / 720) + t2 * Scalar(1.0 / 40320))));
  } else {
    sinc = sin(theta) / theta;
    dsinc_over_theta = (theta * cos(theta) - sin(theta)) / (theta * theta * theta);
    cos_theta = cos(theta);
  }
}

}  // namespace conica::detail
