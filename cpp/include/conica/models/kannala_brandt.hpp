// conica/models/kannala_brandt.hpp — the Kannala-Brandt model with four
// coefficients (J. Kannala, S. Brandt, IEEE TPAMI 28(8), 2006; the paper's
// ref. [1]), as OpenCV's fisheye module and Kalibr's "equidistant" use it.
//
// Parameters: fu fv u0 v0 k1 k2 k3 k4.
//
//   theta = atan2(r, z) with r = sqrt(x^2 + y^2)   (so rays past 90 deg project)
//   theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8)
//   m = theta_d (x, y) / r,  p = K m
//
// Validity: X != 0 and theta below the first fold of theta_d(theta) and below
// pi (straight back the direction of (x, y) / r is undefined). Unprojection
// solves theta_d(theta) = |m| by safeguarded Newton to 1e-10 px.
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <type_traits>

#include "conica/models/detail/fold.hpp"
#include "conica/models/detail/intrinsics.hpp"
#include "conica/models/detail/iterative.hpp"
#include "conica/models/detail/small_angle.hpp"
#include "conica/types.hpp"

namespace conica {

template <typename Scalar_ = double>
class KannalaBrandt4 {
 public:
  using Scalar = Scalar_;
  static constexpr int kNumParams = 8;
  static constexpr const char* kName = "kb4";
  static constexpr const char* kClassName = "KannalaBrandt4";
  static constexpr std::array<const char*, kNumParams> kParamNames = {"fu", "fv", "u0", "v0", "k1", "k2", "k3", "k4"};
  using Params = VecN<Scalar, kNumParams>;
  /// Closed bounds of each parameter for an optimiser (params_valid is the
  /// exact domain; bounds that params_valid excludes, such as fu = 0, are
  /// never reached by a converging solve).
  static constexpr std::array<double, kNumParams> kLowerBounds = {0, 0, -kInf, -kInf, -kInf, -kInf, -kInf, -kInf};
  static constexpr std::array<double, kNumParams> kUpperBounds = {kInf, kInf, kInf, kInf, kInf, kInf, kInf, kInf};
  /// The shape a fit starts from when nothing is known: k = 0, the
  /// equidistant lens theta_d = theta.
  static constexpr std::array<double, kNumParams - 4> kNeutralShape = {0.0, 0.0, 0.0, 0.0};
  /// Parameters a calibration holds fixed unless told otherwise: none.
  static constexpr std::array<const char*, 0> kDefaultFixed = {};
  /// Parameters held at their start when the solve does not converge: none
  /// (every solve on the real and synthetic sets converged).
  static constexpr std::array<const char*, 0> kHeldIfUnobservable = {};
  /// The largest ray angle from the axis a fit to another camera uses: no cap.
  static constexpr double kMaxFitAngle = kPi;
  /// The start of a fit of this model to a solved EUCM camera: its fu fv u0 v0
  /// and the neutral shape.
  static VecN<double, kNumParams> seed_from_eucm(const VecN<double, 6>& eucm) {
    return detail::eucm_intrinsics_and<kNumParams>(eucm, kNeutralShape);
  }

  explicit KannalaBrandt4(const Params& params)
      : params_(params),
        theta_max_(compute_theta_max(params)),
        theta_d_max_(theta_d_of(params, theta_max_)),
        inverse_series_(compute_inverse_series(params)) {}
  const Params& params() const { return params_; }

  static bool params_valid(const Params& p, std::string* why = nullptr) {
    return detail::check_common_params(p, kParamNames, why);
  }

  /// The largest ray angle from the optical axis that projects validly.
  double theta_max() const { return theta_max_; }
  /// theta_d(theta_max): unproject accepts |m| below it (near the axis, |m|^2 below its square).
  double theta_d_max() const { return theta_d_max_; }
  /// e1..e4 of the first guess theta = theta_d (1 + e1 theta_d^2 + ... + e4 theta_d^8) of unproject's solve.
  const std::array<double, 4>& inverse_series() const { return inverse_series_; }

  /// Newton steps on t2 near the axis: quadratic from t2 = td2, whose error
  /// there is below k1 * 1e-4 relative, so 4 steps reach double precision.
  static constexpr int kNearAxisNewtonSteps = 4;

  bool valid(const Vec3<Scalar>& X) const {
    using std::atan2;
    using std::sqrt;
    const Scalar r = sqrt(X[0] * X[0] + X[1] * X[1]);
    return (r > Scalar(0) || X[2] > Scalar(0)) && atan2(r, X[2]) < Scalar(theta_max_) && detail::is_finite(r);
  }

  bool project(const Vec3<Scalar>& X, Vec2<Scalar>& uv, Mat23<Scalar>* d_uv_d_X = nullptr,
               Mat2N<Scalar, kNumParams>* d_uv_d_params = nullptr) const {
    using std::atan2;
    using std::sqrt;
    const Scalar &x = X[0], &y = X[1], &z = X[2];
    const Scalar r2 = x * x + y * y;
    // g = theta / r, (dg/dr) / r and t2 = theta^2; near the axis from r^2
    // alone (no sqrt, so that Jets have finite derivatives on the axis too).
    Scalar g, dg_dr_over_r, t2;
    if (z > Scalar(0) && r2 < Scalar(detail::kSmallAngle * detail::kSmallAngle) * z * z) {
      detail::atan_over_r_near_axis(r2, z, g, dg_dr_over_r);
      t2 = r2 * g * g;
      if (!(detail::scalar_part(t2) < theta_max_ * theta_max_)) {
        uv.setConstant(detail::quiet_nan<Scalar>());
        return false;
      }
    } else {
      const Scalar r = sqrt(r2);
      const Scalar theta = atan2(r, z);
      // r and z infinite leave no direction (theta / r would be 0 * inf).
      if (!(r > Scalar(0) || z > Scalar(0)) || !(theta < Scalar(theta_max_)) || !detail::is_finite(r)) {
        uv.setConstant(detail::quiet_nan<Scalar>());
        return false;
      }
      g = theta / r;
      dg_dr_over_r = (r * z / (r2 + z * z) - theta) / (r2 * r);
      t2 = theta * theta;
    }
    // m = P(theta) g (x, y) with P = theta_d / theta and g = theta / r.
    const Scalar P = poly(t2);
    const Vec2<Scalar> m(P * g * x, P * g * y);
    uv = detail::pixel_from_normalized(params_, m);
    if (d_uv_d_X) {
      // dP/dX = P'(theta) dtheta/dX = Q theta dtheta/dX with Q = P'(theta) / theta,
      // dtheta/dx = z x / (r rho^2) and dtheta/dz = -r / rho^2, so
      // dP/dx = Q g z x / rho^2 and dP/dz = -Q g r^2 / rho^2.
      const Scalar rho2 = r2 + z * z;
      const Scalar Q = poly_derivative_over_theta(t2);
      const Vec3<Scalar> d_P(Q * g * z * x / rho2, Q * g * z * y / rho2, -Q * g * r2 / rho2);
      const Vec3<Scalar> d_g(dg_dr_over_r * x, dg_dr_over_r * y, -Scalar(1) / rho2);
      const Vec3<Scalar> d_Pg = d_P * g + P * d_g;
      Mat23<Scalar> d_m_d_X;
      d_m_d_X.row(0) = x * d_Pg.transpose();
      d_m_d_X.row(1) = y * d_Pg.transpose();
      d_m_d_X(0, 0) += P * g;
      d_m_d_X(1, 1) += P * g;
      *d_uv_d_X = detail::scale_by_focal(params_, d_m_d_X);
    }
    if (d_uv_d_params) {
      Eigen::Matrix<Scalar, 2, 4> d_m_d_k;
      Scalar power = t2;
      for (int i = 0; i < 4; ++i, power *= t2) {
        d_m_d_k(0, i) = g * x * power;
        d_m_d_k(1, i) = g * y * power;
      }
      detail::fill_d_uv_d_params(params_, m, d_m_d_k, *d_uv_d_params);
    }
    return true;
  }

  bool unproject(const Vec2<Scalar>& uv, Vec3<Scalar>& ray, Mat32<Scalar>* d_ray_d_uv = nullptr) const {
    using std::cos;
    using std::sin;
    using std::sqrt;
    const Vec2<Scalar> m = detail::normalized_from_pixel(params_, uv);
    const Scalar td2 = m.squaredNorm();  // theta_d^2
    // ray = (s mx, s my, cos theta) with s = sin(theta) / theta_d = sinc(theta) / P(theta).
    Scalar t2, theta, s, cos_theta;  // theta^2 and (away from the axis) theta
    const bool near_axis = td2 < Scalar(detail::kSmallAngle * detail::kSmallAngle);
    if (near_axis) {
      // theta P(theta) = theta_d solved for theta^2 from theta_d^2 alone,
      // t2 P(t2)^2 = td2, by Newton from t2 = td2 (Jet-safe on the axis).
      if (!(detail::scalar_part(td2) < theta_d_max_ * theta_d_max_)) {
        ray.setConstant(detail::quiet_nan<Scalar>());
        return false;
      }
      t2 = td2;
      for (int it = 0; it < kNearAxisNewtonSteps; ++it) {
        const Scalar P = poly(t2);
        t2 -= (t2 * P * P - td2) / (P * P + t2 * P * poly_derivative_over_theta(t2));
      }
      theta = Scalar(0);  // not used near the axis
      Scalar sinc, dsinc_over_theta;
      detail::sinc_cos(near_axis, t2, theta, sinc, dsinc_over_theta, cos_theta);
      s = sinc / poly(t2);
    } else {
      // 1 / theta_d taken here, where the division overlaps the solve.
      const Scalar theta_d = sqrt(td2), inv_theta_d = Scalar(1) / theta_d;
      if (!solve_theta(theta_d, detail::scalar_part(td2), theta)) {
        ray.setConstant(detail::quiet_nan<Scalar>());
        return false;
      }
      t2 = theta * theta;
      s = sin(theta) * inv_theta_d;
      cos_theta = cos(theta);
    }
    ray << s * m[0], s * m[1], cos_theta;
    if (d_ray_d_uv) {
      // d theta / d theta_d = 1 / f' with f' = d theta_d / d theta;
      // (ds/dtheta) / theta = (dsinc_over_theta P - sinc Q) / P^2.
      Scalar sinc, dsinc_over_theta, unused_cos;
      detail::sinc_cos(near_axis, t2, theta, sinc, dsinc_over_theta, unused_cos);
      const Scalar P = poly(t2), Q = poly_derivative_over_theta(t2);
      const Scalar f_prime = P + t2 * Q;
      const Scalar ds_over_theta = (dsinc_over_theta * P - sinc * Q) / (P * P);
      // d s / d m_j = (ds/dtheta) (1 / f') m_j / theta_d = ds_over_theta / (P f') m_j
      const Scalar c = ds_over_theta / (P * f_prime);
      Mat32<Scalar> d_ray_d_m;
      for (int j = 0; j < 2; ++j) {
        d_ray_d_m(0, j) = c * m[j] * m[0];
        d_ray_d_m(1, j) = c * m[j] * m[1];
        d_ray_d_m(2, j) = -s * m[j] / f_prime;  // -sin(theta) dtheta/dm_j
        d_ray_d_m(j, j) += s;
      }
      d_ray_d_uv->col(0) = d_ray_d_m.col(0) / params_[0];
      d_ray_d_uv->col(1) = d_ray_d_m.col(1) / params_[1];
    }
    return true;
  }

 private:
  /// P(theta) = theta_d / theta = 1 + k1 t2 + k2 t2^2 + k3 t2^3 + k4 t2^4.
  Scalar poly(const Scalar& t2) const {
    return Scalar(1) + t2 * (params_[4] + t2 * (params_[5] + t2 * (params_[6] + t2 * params_[7])));
  }

  /// Q(theta) = P'(theta) / theta = 2 k1 + 4 k2 t2 + 6 k3 t2^2 + 8 k4 t2^3.
  Scalar poly_derivative_over_theta(const Scalar& t2) const {
    return Scalar(2) * params_[4] +
           t2 * (Scalar(4) * params_[5] + t2 * (Scalar(6) * params_[6] + t2 * Scalar(8) * params_[7]));
  }

  /// theta in [0, theta_max) with theta_d(theta) = target, by the safeguarded
  /// 1-D solver on doubles from the inverse series of theta_d (over an image
  /// two or three evaluations of theta_d); for Jets then one Newton step in
  /// Scalar, which carries d theta / d target = 1 / theta_d'(theta) and the
  /// derivatives in k1..k4. `target2` is target^2 (so that the first guess
  /// need not wait for the square root).
  bool solve_theta(const Scalar& target, double target2, Scalar& theta) const {
    const double want = detail::scalar_part(target);
    if (!(want < theta_d_max_)) return false;
    const double tol = detail::normalized_tolerance<Scalar>(
        std::max(detail::scalar_part(params_[0]), detail::scalar_part(params_[1])), want);
    const std::array<double, 4>& e = inverse_series_;
    const double target4 = target2 * target2;
    double t = want * ((1 + e[0] * target2) + target4 * ((e[1] + e[2] * target2) + target4 * e[3]));
    auto f_and_df = [this](double x, double& f, double& df) {
      f = theta_d_of(params_, x);
      df = d_theta_d_of(params_, x);
    };
    if (!detail::solve_increasing(f_and_df, want, 0.0, theta_max_, 0.5 * tol, t)) return false;
    if constexpr (std::is_floating_point_v<Scalar>) {
      theta = Scalar(t);
    } else {
      const Scalar t0(t), t2 = t0 * t0;
      theta = t0 - (t0 * poly(t2) - target) / (poly(t2) + t2 * poly_derivative_over_theta(t2));
    }
    return true;
  }

  /// theta_d(theta) and d theta_d / d theta on double values (for the
  /// precomputed limits and the 1-D solve; the Scalar path uses poly()). The
  /// polynomials in t2 are in Estrin's form, (1 + k1 t2) + t2^2 ((k2 + k3 t2)
  /// + t2^2 k4): the same terms as Horner's, in two short chains of
  /// dependent operations instead of one long one (the solve waits on them).
  static double theta_d_of(const Params& p, double theta) {
    const double t2 = theta * theta, t4 = t2 * t2;
    const double k1 = detail::scalar_part(p[4]), k2 = detail::scalar_part(p[5]), k3 = detail::scalar_part(p[6]),
                 k4 = detail::scalar_part(p[7]);
    return theta * ((1 + k1 * t2) + t4 * ((k2 + k3 * t2) + t4 * k4));
  }
  static double d_theta_d_of(const Params& p, double theta) {
    const double t2 = theta * theta, t4 = t2 * t2;
    const double k1 = detail::scalar_part(p[4]), k2 = detail::scalar_part(p[5]), k3 = detail::scalar_part(p[6]),
                 k4 = detail::scalar_part(p[7]);
    return (1 + 3 * k1 * t2) + t4 * ((5 * k2 + 7 * k3 * t2) + t4 * (9 * k4));
  }

  /// e1..e4 of theta = theta_d (1 + e1 theta_d^2 + ... + e4 theta_d^8), the
  /// reversion of theta_d = theta + k1 theta^3 + ... + k4 theta^9 to that order
  /// (substituting one series into the other leaves theta_d + O(theta_d^11)).
  /// Only a first guess: far out it diverges, and the solver clamps it.
  static std::array<double, 4> compute_inverse_series(const Params& p) {
    const double a = detail::scalar_part(p[4]), b = detail::scalar_part(p[5]), c = detail::scalar_part(p[6]),
                 d = detail::scalar_part(p[7]);
    return {-a, 3 * a * a - b, -12 * a * a * a + 8 * a * b - c,
            55 * a * a * a * a - 55 * a * a * b + 5 * b * b + 10 * a * c - d};
  }

  static double compute_theta_max(const Params& p) {
    return std::min(kPi,
                    detail::first_nonpositive([&p](double t) { return d_theta_d_of(p, t); }, 1e-6, kPi, 4096, false));
  }

  Params params_;
  double theta_max_;                      // the largest valid ray angle
  double theta_d_max_;                    // theta_d(theta_max_): the largest |m| that unprojects
  std::array<double, 4> inverse_series_;  // the first guess of solve_theta
};

}  // namespace conica
