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
// Validity: r^2 below `fold_r2`, the first radius where the mapping stops
// being locally invertible: the first zero of d(r D(r))/dr or of the
// denominator, or, with tangential terms, of det(d md / d m) on any of 32
// directions; beyond it two points of the plane would share a pixel.
#pragma once

#include <Eigen/LU>
#include <array>
#include <cmath>
#include <limits>
#include <type_traits>

#include "conica/models/detail/fold.hpp"
#include "conica/models/detail/intrinsics.hpp"
#include "conica/models/detail/iterative.hpp"
#include "conica/types.hpp"

namespace conica::detail {

template <typename S>
class RadialTangential {
 public:
  static constexpr int kNumCoeffs = 8;
  using Coeffs = Eigen::Matrix<S, kNumCoeffs, 1>;

  explicit RadialTangential(const Coeffs& c)
      : c_(c), cd_(values_of(c)), fold_r2_(compute_fold_r2(cd_)), inverse_series_(compute_inverse_series(cd_)) {}

  /// r^2 on the normalised plane where the mapping stops being invertible.
  double fold_r2() const { return fold_r2_; }
  /// e1, e2 of undistort's first guess m = md (1 + e1 |md|^2 + e2 |md|^4).
  const std::array<double, 2>& inverse_series() const { return inverse_series_; }
  /// The most Newton steps undistort takes from that guess before the robust path.
  static constexpr int kSeriesNewtonSteps = 8;  // quadratic convergence needs 2 to 4 over an image
  template <typename T>
  bool valid_r2(const T& r2) const {
    return scalar_part(r2) < fold_r2_;
  }

  Vec2<S> distort(const Vec2<S>& m, Mat22<S>* d_md_d_m = nullptr,
                  Eigen::Matrix<S, 2, kNumCoeffs>* d_md_d_coeffs = nullptr) const {
    return distort_with(c_, m, d_md_d_m, d_md_d_coeffs);
  }

  /// `distort` with coefficients c of any scalar type T (the fold search
  /// below runs it on doubles).
  template <typename T>
  static Vec2<T> distort_with(const Eigen::Matrix<T, kNumCoeffs, 1>& c, const Vec2<T>& m, Mat22<T>* d_md_d_m,
                              Eigen::Matrix<T, 2, kNumCoeffs>* d_md_d_coeffs) {
    const T &x = m[0], &y = m[1];
    const T &p1 = c[6], &p2 = c[7];
    const T r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
    const T num = T(1) + c[0] * r2 + c[1] * r4 + c[2] * r6;
    const T den = T(1) + c[3] * r2 + c[4] * r4 + c[5] * r6;
    const T inv_den = T(1) / den;
    const T D = num * inv_den;
    const Vec2<T> md(x * D + T(2) * p1 * x * y + p2 * (r2 + T(2) * x * x),
                     y * D + p1 * (r2 + T(2) * y * y) + T(2) * p2 * x * y);
    if (d_md_d_m) {
      const T d_num = c[0] + T(2) * c[1] * r2 + T(3) * c[2] * r4;
      const T d_den = c[3] + T(2) * c[4] * r2 + T(3) * c[5] * r4;
      const T dD_dr2 = (d_num - D * d_den) * inv_den;  // (num' den - num den') / den^2
      const T cross = T(2) * x * y * dD_dr2 + T(2) * p1 * x + T(2) * p2 * y;
      *d_md_d_m << D + T(2) * x * x * dD_dr2 + T(2) * p1 * y + T(6) * p2 * x, cross,  //
          cross, D + T(2) * y * y * dD_dr2 + T(6) * p1 * y + T(2) * p2 * x;
    }
    if (d_md_d_coeffs) {
      const T powers[3] = {r2, r4, r6};
      for (int i = 0; i < 3; ++i) {
        (*d_md_d_coeffs)(0, i) = x * powers[i] * inv_den;
        (*d_md_d_coeffs)(1, i) = y * powers[i] * inv_den;
        (*d_md_d_coeffs)(0, 3 + i) = -x * D * powers[i] * inv_den;
        (*d_md_d_coeffs)(1, 3 + i) = -y * D * powers[i] * inv_den;
      }
      (*d_md_d_coeffs)(0, 6) = T(2) * x * y;
      (*d_md_d_coeffs)(1, 6) = r2 + T(2) * y * y;
      (*d_md_d_coeffs)(0, 7) = r2 + T(2) * x * x;
      (*d_md_d_coeffs)(1, 7) = T(2) * x * y;
    }
    return md;
  }

  /// m on the normalised plane of pixel uv: K^-1 (eq. 2), then `undistort` to
  /// kUnprojectTolerancePx; and, when asked, dm/duv by the inverse function
  /// theorem. `params` are the model's (fu fv u0 v0 first).
  template <int N>
  bool undistort_pixel(const VecN<S, N>& params, const Vec2<S>& uv, Vec2<S>& m, Mat22<S>* d_m_d_uv) const {
    const Vec2<S> md = normalized_from_pixel(params, uv);
    const double tol =
        normalized_tolerance<S>(std::max(scalar_part(params[0]), scalar_part(params[1])), norm_of(values_of(md)));
    Mat22<S> d_md_d_m;
    if (!undistort(md, m, tol, &d_md_d_m)) return false;
    if (d_m_d_uv) {
      const Mat22<S> d_m_d_md = d_md_d_m.inverse();
      d_m_d_uv->col(0) = d_m_d_md.col(0) / params[0];
      d_m_d_uv->col(1) = d_m_d_md.col(1) / params[1];
    }
    return true;
  }

  /// Inverts `distort` until the residual is below `tolerance` (normalised
  /// units), on double values: Newton's method in 2-D from the inverse series
  /// of the radial part, and where that does not converge steadily inside the
  /// valid disc, from the radial part solved alone. For Jets then one Newton
  /// step in S, which carries dm/dmd and dm/dcoeffs. Returns false, leaving m
  /// undefined, if neither converges inside the valid region.
  bool undistort(const Vec2<S>& md, Vec2<S>& m, double tolerance, Mat22<S>* d_md_d_m = nullptr) const {
    const Vec2<double> target = values_of(md);
    Vec2<double> solution;
    Mat22<double> J;
    if (!newton_from_series(target, tolerance, solution, J) &&
        !newton_from_radial_solution(target, tolerance, solution, J)) {
      return false;
    }
    if constexpr (std::is_floating_point_v<S>) {
      m = solution.template cast<S>();
      if (d_md_d_m) *d_md_d_m = J.template cast<S>();
      return true;
    } else {
      const Vec2<S> start = solution.template cast<S>();
      Mat22<S> J_s;
      const Vec2<S> residual = distort(start, &J_s) - md;
      m = start - J_s.inverse() * residual;
      if (d_md_d_m) *d_md_d_m = J_s;
      return valid_r2(m.squaredNorm());
    }
  }

 private:
  using DoubleCoeffs = Eigen::Matrix<double, kNumCoeffs, 1>;

  static DoubleCoeffs values_of(const Coeffs& c) {
    DoubleCoeffs d;
    for (int i = 0; i < kNumCoeffs; ++i) d[i] = scalar_part(c[i]);
    return d;
  }
  static Vec2<double> values_of(const Vec2<S>& v) { return {scalar_part(v[0]), scalar_part(v[1])}; }

  /// |v|, through hypot only where v^2 overflows (written out in scalars, as
  /// newton_from_series says why).
  static double norm_of(const Vec2<double>& v) {
    const double n = std::sqrt(v[0] * v[0] + v[1] * v[1]);
    return std::isfinite(n) ? n : std::hypot(v[0], v[1]);
  }

  /// Newton's method in 2-D from m = md (1 + e1 s + e2 s^2), s = |md|^2, the
  /// radial part's inverse series (compute_inverse_series): over an image two
  /// to four steps. Gives up (false) at the first step that does not shrink
  /// the residual or that leaves the valid disc (far out, where the series
  /// diverges, or next to the fold); undistort then takes the robust path.
  /// The 2-vector arithmetic is written out in scalars: Eigen's packet
  /// squaredNorm and products of a vector just stored as two scalars stall on
  /// store forwarding, which made the binding's batch loop 1.8 times slower.
  bool newton_from_series(const Vec2<double>& md, double tolerance, Vec2<double>& m, Mat22<double>& J) const {
    const double s = md[0] * md[0] + md[1] * md[1];
    const double scale = 1 + s * (inverse_series_[0] + s * inverse_series_[1]);
    m = {md[0] * scale, md[1] * scale};
    if (!valid_r2(m[0] * m[0] + m[1] * m[1])) return false;
    double previous_error2 = std::numeric_limits<double>::infinity();
    for (int it = 0; it < kSeriesNewtonSteps; ++it) {
      const Vec2<double> md_at_m = distort_with<double>(cd_, m, &J, nullptr);
      const double ex = md_at_m[0] - md[0], ey = md_at_m[1] - md[1], error2 = ex * ex + ey * ey;
      if (!(error2 < previous_error2)) return false;
      previous_error2 = error2;
      // m - J^-1 (ex, ey) by Cramer's rule; on the last pass a free gain in accuracy.
      const double inv_det = 1 / (J(0, 0) * J(1, 1) - J(0, 1) * J(1, 0));
      const double x = m[0] - (J(1, 1) * ex - J(0, 1) * ey) * inv_det;
      const double y = m[1] - (J(0, 0) * ey - J(1, 0) * ex) * inv_det;
      if (!valid_r2(x * x + y * y)) return false;
      m = {x, y};
      if (error2 <= tolerance * tolerance) return true;
    }
    return false;
  }

  /// The radial part alone, r D(r) = |md|, by the safeguarded 1-D solver
  /// (robust from any start, even far out where the polynomial's high powers
  /// dominate), then Newton's method in 2-D for the tangential terms, each
  /// step halved until it stays inside the valid disc.
  bool newton_from_radial_solution(const Vec2<double>& md, double tolerance, Vec2<double>& m, Mat22<double>& J) const {
    constexpr int kMaxIterations = 50;
    const double rd = norm_of(md);
    double r = 0;
    if (rd > 0) {
      double hi = std::isfinite(fold_r2_) ? std::sqrt(fold_r2_) : std::max(1.0, 2 * rd);
      double f_hi, df_hi;
      radial_and_derivative(hi, f_hi, df_hi);
      if (!std::isfinite(fold_r2_)) {
        for (int k = 0; k < 64 && f_hi < rd; ++k) radial_and_derivative(hi *= 2, f_hi, df_hi);
      }
      // The radial solve is only the start of the 2-D Newton below: the
      // tangential terms may carry a valid point's |md| past f(hi).
      r = rd;
      if (!solve_increasing([this](double x, double& f, double& df) { radial_and_derivative(x, f, df); },
                            std::min(rd, f_hi), 0.0, hi, 0.5 * tolerance, r)) {
        return false;
      }
    }
    m = rd > 0 ? Vec2<double>(md * (r / rd)) : md;
    for (int it = 0; it < kMaxIterations; ++it) {
      const Vec2<double> residual = distort_with<double>(cd_, m, &J, nullptr) - md;
      const double error = norm_of(residual);
      if (!std::isfinite(error)) return false;
      Vec2<double> step = J.inverse() * residual;
      for (int h = 0; h < 60 && !valid_r2((m - step).squaredNorm()); ++h) step *= 0.5;
      m -= step;
      if (error <= tolerance) return valid_r2(m.squaredNorm());
    }
    return false;
  }

  /// num(s), den(s) of eq. 5 and their derivatives in s = r^2.
  struct RadialTerms {
    double num, den, d_num, d_den;
  };
  static RadialTerms radial_terms(const DoubleCoeffs& c, double s) {
    return {1 + s * (c[0] + s * (c[1] + s * c[2])), 1 + s * (c[3] + s * (c[4] + s * c[5])),
            c[0] + s * (2 * c[1] + s * 3 * c[2]), c[3] + s * (2 * c[4] + s * 3 * c[5])};
  }

  /// r D(r) and its derivative in r, on double values (no tangential part):
  /// d(r D(r))/dr = P(s) / den(s)^2 with P = num den + 2 s (num' den - num den').
  void radial_and_derivative(double r, double& f, double& df) const {
    const double s = r * r;
    const RadialTerms t = radial_terms(cd_, s);
    f = r * t.num / t.den;
    df = (t.num * t.den + 2 * s * (t.d_num * t.den - t.num * t.d_den)) / (t.den * t.den);
  }

  /// The largest disc r^2 < fold_r2 of the normalised plane on which the
  /// distortion is locally invertible: below the first zero of d(r D(r))/dr
  /// or of the denominator (the radial fold), and below the first radius, on
  /// any of kAzimuths directions, where det(d md / d m) reaches 0 (where the
  /// tangential terms fold the mapping earlier).
  static double compute_fold_r2(const DoubleCoeffs& c) {
    // The sign of d(r D(r))/dr is that of P(s); the mapping folds where P or den reaches 0.
    auto derivative_sign = [&c](double s) {
      const RadialTerms t = radial_terms(c, s);
      return std::min(t.den, t.num * t.den + 2 * s * (t.d_num * t.den - t.num * t.d_den));
    };
    constexpr double kSmallestR2 = 1e-12, kLargestR2 = 1e8;  // r from 1e-6 to 1e4 (89.994 deg for a pinhole)
    double fold = first_nonpositive(derivative_sign, kSmallestR2, kLargestR2, 2000, true);
    if (c[6] == 0.0 && c[7] == 0.0) return fold;  // radial only: det = D d(rD)/dr
    constexpr int kAzimuths = 32;
    const double r_max = std::sqrt(std::min(fold, kLargestR2));
    for (int a = 0; a < kAzimuths; ++a) {
      const double phi = 2 * kPi * a / kAzimuths;
      const double cp = std::cos(phi), sp = std::sin(phi);
      auto det = [&](double r) {
        Mat22<double> J;
        distort_with<double>(c, Vec2<double>(r * cp, r * sp), &J, nullptr);
        return J.determinant();
      };
      const double r = first_nonpositive(det, 1e-6, r_max, 256, true);
      fold = std::min(fold, r * r);
    }
    return fold;
  }

  /// e1, e2 of the radial part's inverse series r = rd (1 + e1 rd^2 + e2 rd^4):
  /// D(r) = 1 + a1 r^2 + a2 r^4 + O(r^6) with a1 = k1 - k4 and
  /// a2 = k2 - k5 - k4 a1 (eq. 5 expanded), reverted: e1 = -a1, e2 = 3 a1^2 - a2.
  static std::array<double, 2> compute_inverse_series(const DoubleCoeffs& c) {
    const double a1 = c[0] - c[3], a2 = c[1] - c[4] - c[3] * a1;
    return {-a1, 3 * a1 * a1 - a2};
  }

  Coeffs c_;
  DoubleCoeffs cd_;  // c_ without derivative parts, for the double-only solves and searches
  double fold_r2_;
  std::array<double, 2> inverse_series_;
};

}  // namespace conica::detail
