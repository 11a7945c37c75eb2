// conica/models/detail/radial_tangential.hpp — the radial and tangential
// distortion of a point m on the normalised plane, shared by Pinhole (eq. 4-5,
// OpenCV's rational model) and UCM-D (eq. 7, Mei and Rives 2007):
//
//   D(r) = (1 + k1 r^2 + k2 r^4 + k3 r^6) / (1 + k4 r^2 + k5 r^4 + k6 r^6)   (eq. 5)
//   md = D(r) m + delta(m),
//   delta = (2 p1 x y + p2 (r^2 + 2 x^2),  p1 (r^2 + 2 y^2) + 2 p2 x y)       (eq. 7)
//
// UCM-D has no denominator (k4 = k5 = k6 = 0) and the paper's k4, k5 are the
// tangential p1, p2 here. Coefficient order of d_md_d_coeffs: k1..k6, p1, p2.
//
// Validity: r^2 below the first zero of d(r D(r))/dr or of the denominator
// (`fold_r2`); beyond it the radial mapping turns back.
#pragma once

#include <array>
#include <cmath>
#include <limits>

#include <Eigen/LU>

#include "conica/models/detail/fold.hpp"
#include "conica/models/detail/iterative.hpp"
#include "conica/types.hpp"

namespace conica::detail {

template <typename S>
class RadialTangential {
 public:
  static constexpr int kNumCoeffs = 8;
  using Coeffs = Eigen::Matrix<S, kNumCoeffs, 1>;

  explicit RadialTangential(const Coeffs& c) : c_(c), fold_r2_(compute_fold_r2(c)) {}

  /// r^2 on the normalised plane where the radial mapping stops increasing.
  double fold_r2() const { return fold_r2_; }
  bool valid_r2(const S& r2) const { return scalar_part(r2) < fold_r2_; }

  Vec2<S> distort(const Vec2<S>& m, Mat22<S>* d_md_d_m = nullptr,
                  Eigen::Matrix<S, 2, kNumCoeffs>* d_md_d_coeffs = nullptr) const {
    const S &x = m[0], &y = m[1];
    const S &p1 = c_[6], &p2 = c_[7];
    const S r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
    const S num = S(1) + c_[0] * r2 + c_[1] * r4 + c_[2] * r6;
    const S den = S(1) + c_[3] * r2 + c_[4] * r4 + c_[5] * r6;
    const S D = num / den;
    const Vec2<S> md(x * D + S(2) * p1 * x * y + p2 * (r2 + S(2) * x * x),
                     y * D + p1 * (r2 + S(2) * y * y) + S(2) * p2 * x * y);
    if (d_md_d_m) {
      const S d_num = c_[0] + S(2) * c_[1] * r2 + S(3) * c_[2] * r4;
      const S d_den = c_[3] + S(2) * c_[4] * r2 + S(3) * c_[5] * r4;
      const S dD_dr2 = (d_num * den - num * d_den) / (den * den);
      const S cross = S(2) * x * y * dD_dr2 + S(2) * p1 * x + S(2) * p2 * y;
      *d_md_d_m << D + S(2) * x * x * dD_dr2 + S(2) * p1 * y + S(6) * p2 * x, cross,  //
          cross, D + S(2) * y * y * dD_dr2 + S(6) * p1 * y + S(2) * p2 * x;
    }
    if (d_md_d_coeffs) {
      const S powers[3] = {r2, r4, r6};
      for (int i = 0; i < 3; ++i) {
        (*d_md_d_coeffs)(0, i) = x * powers[i] / den;
        (*d_md_d_coeffs)(1, i) = y * powers[i] / den;
        (*d_md_d_coeffs)(0, 3 + i) = -x * D * powers[i] / den;
        (*d_md_d_coeffs)(1, 3 + i) = -y * D * powers[i] / den;
      }
      (*d_md_d_coeffs)(0, 6) = S(2) * x * y;
      (*d_md_d_coeffs)(1, 6) = r2 + S(2) * y * y;
      (*d_md_d_coeffs)(0, 7) = r2 + S(2) * x * x;
      (*d_md_d_coeffs)(1, 7) = S(2) * x * y;
    }
    return md;
  }

  /// Inverts `distort`: first the radial part alone, r D(r) = |md|, by the
  /// safeguarded 1-D solver (robust from any start, even far out where the
  /// polynomial's high powers dominate), then Newton's method in 2-D for the
  /// tangential terms, until the residual is below `tolerance` (normalised
  /// units). Returns false, leaving m undefined, if it does not converge
  /// inside the valid region.
  bool undistort(const Vec2<S>& md, Vec2<S>& m, double tolerance, Mat22<S>* d_md_d_m = nullptr) const {
    constexpr int kMaxIterations = 50;
    const double rd = std::hypot(scalar_part(md[0]), scalar_part(md[1]));
    double r = 0;
    if (rd > 0) {
      double hi = std::isfinite(fold_r2_) ? std::sqrt(fold_r2_) : std::max(1.0, 2 * rd);
      double f_hi, df_hi;
      radial_and_derivative(hi, f_hi, df_hi);
      if (std::isfinite(fold_r2_)) {
        if (!(f_hi > rd)) return false;  // beyond the image of the valid region
      } else {
        for (int k = 0; k < 64 && f_hi < rd; ++k) radial_and_derivative(hi *= 2, f_hi, df_hi);
      }
      if (!solve_increasing([this](double x, double& f, double& df) { radial_and_derivative(x, f, df); },
                            rd, 0.0, hi, 0.5 * tolerance, r)) {
        return false;
      }
    }
    m = rd > 0 ? Vec2<S>(md * S(r / rd)) : md;
    Mat22<S> J;
    for (int it = 0; it < kMaxIterations; ++it) {
      const Vec2<S> residual = distort(m, &J) - md;
      const double err = std::hypot(scalar_part(residual[0]), scalar_part(residual[1]));
      if (!std::isfinite(err)) return false;
      const Vec2<S> step = J.inverse() * residual;
      m -= step;  // on the last pass this step also carries dm/dmd for Jets
      if (err <= tolerance) {
        if (d_md_d_m) *d_md_d_m = J;
        return valid_r2(m.squaredNorm());
      }
    }
    return false;
  }

 private:
  /// r D(r) and its derivative in r, on double values (no tangential part).
  void radial_and_derivative(double r, double& f, double& df) const {
    const double s = r * r;
    const double num = 1 + s * (scalar_part(c_[0]) + s * (scalar_part(c_[1]) + s * scalar_part(c_[2])));
    const double den = 1 + s * (scalar_part(c_[3]) + s * (scalar_part(c_[4]) + s * scalar_part(c_[5])));
    const double d_num = scalar_part(c_[0]) + s * (2 * scalar_part(c_[1]) + s * 3 * scalar_part(c_[2]));
    const double d_den = scalar_part(c_[3]) + s * (2 * scalar_part(c_[4]) + s * 3 * scalar_part(c_[5]));
    f = r * num / den;
    df = (num * den + 2 * s * (d_num * den - num * d_den)) / (den * den);
  }

  static double compute_fold_r2(const Coeffs& c) {
    const double k1 = scalar_part(c[0]), k2 = scalar_part(c[1]), k3 = scalar_part(c[2]);
    const double k4 = scalar_part(c[3]), k5 = scalar_part(c[4]), k6 = scalar_part(c[5]);
    // d(r D(r))/dr = P(s) / den(s)^2 with s = r^2 and
    // P = num den + 2 s (num' den - num den'); the mapping folds where P or den reaches 0.
    auto derivative_sign = [=](double s) {
      const double num = 1 + s * (k1 + s * (k2 + s * k3));
      const double den = 1 + s * (k4 + s * (k5 + s * k6));
      const double d_num = k1 + s * (2 * k2 + s * 3 * k3);
      const double d_den = k4 + s * (2 * k5 + s * 3 * k6);
      return std::min(den, num * den + 2 * s * (d_num * den - num * d_den));
    };
    constexpr double kSmallestR2 = 1e-12, kLargestR2 = 1e8;  // r from 1e-6 to 1e4 (89.994 deg for a pinhole)
    return first_nonpositive(derivative_sign, kSmallestR2, kLargestR2, 2000, true);
  }

  Coeffs c_;
  double fold_r2_;
};

}  // namespace conica::detail
