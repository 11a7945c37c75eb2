// conica/models/fov.hpp — the field-of-view model of F. Devernay and
// O. Faugeras, "Straight lines have to be straight", Machine Vision and
// Applications 13(1), 2001: Kalibr's "fov" distortion and Basalt's FovCamera.
//
// Parameters: fu fv u0 v0 w, with w in (0, pi), the field of view of the ideal
// fish-eye lens the model describes.
//
// Devernay and Faugeras map the perspective radius r_u = r / z to the
// distorted one, r_d = atan(2 r_u tan(w / 2)) / w, and back,
// r_u = tan(r_d w) / (2 tan(w / 2)). With atan2 the same mapping goes on past
// 90 deg (Basalt's form); with c = 2 tan(w / 2):
//
//   r = sqrt(x^2 + y^2),  d = atan2(c r, z) / w
//   m = d (x, y) / r,  p = K m
//
// and on the axis (r -> 0, z > 0) m = (x, y) c / (w z).
//
// Validity (one predicate, `valid`): for a ray at angle theta from the axis
// the angle a = atan2(c sin theta, cos theta) rises strictly from 0 to pi as
// theta goes from 0 to pi (da/dtheta = c / (cos^2 theta + c^2 sin^2 theta) > 0),
// so the image radius |m| = a / w rises strictly to pi / w and never folds:
// every ray projects but the one straight back (and the origin), where
// (x, y) / r has no direction. In floating point the test is a < pi, which
// also rejects the rays within rounding of straight back, whose image radius
// would round to pi / w; non-finite points are invalid, except those whose
// direction is the axis, (x, y, +inf) with finite x, y (the principal point).
//
// Unprojection, in closed form: phi = w |m| must be < pi (the image of
// theta < pi); then tan theta = sin phi / (c cos phi), so the ray is
//   (sin phi m / |m|, c cos phi) normalised
//   = (sin theta m / |m|, cos theta) with theta = atan2(sin phi, c cos phi),
// computed as (w sinc(phi) m, c cos phi) / |...| so that no division by |m|
// remains.
//
// Near the axis (c r < 1e-2 z) d / r and its derivative come from the Taylor
// series of atan(t) / t, and near the image centre (phi < 1e-2) sinc and cos
// from theirs (detail/small_angle.hpp), as KB4's: exact to double precision
// there, and smooth for ceres::Jet on the axis itself.
#pragma once

#include <array>
#include <cmath>
#include <string>

#include "conica/models/detail/intrinsics.hpp"
#include "conica/models/detail/small_angle.hpp"
#include "conica/types.hpp"

namespace conica {

template <typename Scalar_ = double>
class FOV {
 public:
  using Scalar = Scalar_;
  static constexpr int kNumParams = 5;
  static constexpr const char* kName = "fov";
  static constexpr const char* kClassName = "FOV";
  static constexpr std::array<const char*, kNumParams> kParamNames = {"fu", "fv", "u0", "v0", "w"};
  using Params = VecN<Scalar, kNumParams>;
  /// Closed bounds of each parameter for an optimiser (params_valid is the
  /// exact domain; bounds that params_valid excludes, such as fu = 0 or
  /// w = pi, are never reached by a converging solve).
  static constexpr std::array<double, kNumParams> kLowerBounds = {0, 0, -kInf, -kInf, 0};
  static constexpr std::array<double, kNumParams> kUpperBounds = {kInf, kInf, kInf, kInf, kPi};
  /// The shape a fit starts from when nothing is known: w = 1 rad (Basalt's
  /// initial value), a fish-eye of moderate strength between the pinhole
  /// (w -> 0) and the equidistant-like w near 2.
  static constexpr std::array<double, kNumParams - 4> kNeutralShape = {1.0};
  /// Parameters a calibration holds fixed unless told otherwise: none.
  static constexpr std::array<const char*, 0> kDefaultFixed = {};
  /// Parameters held at their start when the solve does not converge: none
  /// (every solve on the real and synthetic sets converged).
  static constexpr std::array<const char*, 0> kHeldIfUnobservable = {};
  /// The largest ray angle from the axis a fit to another camera uses: no cap.
  static constexpr double kMaxFitAngle = kPi;
  /// The start of a fit of this model to a solved EUCM camera: the neutral w
  /// and EUCM's focal lengths scaled so that the two agree to first order on
  /// the axis, where FOV's m is (x, y) c / (w z) and EUCM's (x, y) / z.
  static VecN<double, kNumParams> seed_from_eucm(const VecN<double, 6>& eucm) {
    const double w = kNeutralShape[0], scale = w / (2 * std::tan(w / 2));
    VecN<double, kNumParams> out;
    out << eucm[0] * scale, eucm[1] * scale, eucm[2], eucm[3], w;
    return out;
  }

  explicit FOV(const Params& params)
      : params_(params), c_(Scalar(2) * tan_of(params[4] / Scalar(2))), inv_w_(Scalar(1) / params[4]) {}
  const Params& params() const { return params_; }

  /// 2 tan(w / 2) and 1 / w as the constructor computed them (the batch kernels use them).
  const Scalar& c() const { return c_; }
  const Scalar& inv_w() const { return inv_w_; }

  /// Parameter domain: common checks, w in (0, pi).
  static bool params_valid(const Params& p, std::string* why = nullptr) {
    if (!detail::check_common_params(p, kParamNames, why)) return false;
    const double w = detail::scalar_part(p[4]);
    if (!(w > 0.0 && w < kPi)) return detail::domain_error(why, "w", w, "in (0, pi)");
    return true;
  }

  /// The validity predicate of the projection (see the header comment).
  bool valid(const Vec3<Scalar>& X) const {
    using std::atan2;
    using std::sqrt;
    const Scalar s2 = c_ * c_ * (X[0] * X[0] + X[1] * X[1]);
    if (near_axis(s2, X[2])) return true;
    const Scalar s = sqrt(s2);
    return valid_off_axis(s, X[2], atan2(s, X[2]));
  }

  /// Projects X. Jacobians are computed only when asked.
  bool project(const Vec3<Scalar>& X, Vec2<Scalar>& uv, Mat23<Scalar>* d_uv_d_X = nullptr,
               Mat2N<Scalar, kNumParams>* d_uv_d_params = nullptr) const {
    using std::atan2;
    using std::sqrt;
    const Scalar &x = X[0], &y = X[1], &z = X[2];
    // With s = c r: G = atan2(s, z) / s and H = (dG/ds) / s, so that
    // m = g (x, y) with g = d / r = (c / w) G and (dg/dr) / r = (c^3 / w) H.
    const Scalar s2 = c_ * c_ * (x * x + y * y);
    Scalar G, H;
    if (near_axis(s2, z)) {
      detail::atan_over_r_near_axis(s2, z, G, H);
    } else {
      const Scalar s = sqrt(s2);
      const Scalar a = atan2(s, z);
      if (!valid_off_axis(s, z, a)) {
        uv.setConstant(detail::quiet_nan<Scalar>());
        return false;
      }
      G = a / s;
      H = (s * z / (s2 + z * z) - a) / (s2 * s);
    }
    const Scalar g = c_ * inv_w_ * G;
    const Vec2<Scalar> m(g * x, g * y);
    uv = detail::pixel_from_normalized(params_, m);
    if (d_uv_d_X) {
      // dm_i/dx_j = g delta_ij + x_i x_j (dg/dr) / r;  dg/dz = (c / w) dG/dz = -(c / w) / (s^2 + z^2).
      const Scalar h = c_ * c_ * c_ * inv_w_ * H, dg_dz = -c_ * inv_w_ / (s2 + z * z);
      Mat23<Scalar> d_m_d_X;
      d_m_d_X << g + h * x * x, h * x * y, dg_dz * x,  //
          h * x * y, g + h * y * y, dg_dz * y;
      *d_uv_d_X = detail::scale_by_focal(params_, d_m_d_X);
    }
    if (d_uv_d_params) {
      // g = atan2(c r, z) / (w r): dg/dw = (dc/dw z / (s^2 + z^2) - g) / w with dc/dw = 1 + c^2 / 4.
      const Scalar dc_dw = Scalar(1) + c_ * c_ / Scalar(4);
      const Scalar dg_dw = (dc_dw * z / (s2 + z * z) - g) * inv_w_;
      const Eigen::Matrix<Scalar, 2, 1> d_m_d_w(dg_dw * x, dg_dw * y);
      detail::fill_d_uv_d_params(params_, m, d_m_d_w, *d_uv_d_params);
    }
    return true;
  }

  /// Unit ray through pixel uv in closed form (see the header comment).
  bool unproject(const Vec2<Scalar>& uv, Vec3<Scalar>& ray, Mat32<Scalar>* d_ray_d_uv = nullptr) const {
    using std::sqrt;
    const Scalar w = params_[4];
    const Vec2<Scalar> m = detail::normalized_from_pixel(params_, uv);
    const Scalar phi2 = w * w * m.squaredNorm();
    // phi < pi; fails for a NaN or infinite pixel too.
    if (!(phi2 < Scalar(kPi * kPi))) {
      ray.setConstant(detail::quiet_nan<Scalar>());
      return false;
    }
    const bool centre = phi2 < Scalar(detail::kSmallAngle * detail::kSmallAngle);
    const Scalar phi = centre ? Scalar(0) : sqrt(phi2);  // not used at the centre
    Scalar sinc, dsinc_over_phi, cos_phi;
    detail::sinc_cos(centre, phi2, phi, sinc, dsinc_over_phi, cos_phi);
    // q = (w sinc(phi) m, c cos(phi)) = (sin(phi) m / |m|, c cos(phi)).
    const Vec3<Scalar> q(w * sinc * m[0], w * sinc * m[1], c_ * cos_phi);
    Eigen::Matrix<Scalar, 3, 3> d_ray_d_q;
    ray = detail::normalized(q, d_ray_d_uv ? &d_ray_d_q : nullptr);
    if (d_ray_d_uv) {
      // d phi / d m_j = w^2 m_j / phi, so d sinc / d m_j = w^2 m_j (d sinc / d phi) / phi and
      // d cos / d m_j = -w^2 m_j sinc(phi).
      const Scalar w2 = w * w;
      Mat32<Scalar> d_q_d_m;
      for (int j = 0; j < 2; ++j) {
        d_q_d_m(0, j) = w * w2 * dsinc_over_phi * m[0] * m[j];
        d_q_d_m(1, j) = w * w2 * dsinc_over_phi * m[1] * m[j];
        d_q_d_m(2, j) = -c_ * w2 * sinc * m[j];
        d_q_d_m(j, j) += w * sinc;
      }
      const Mat32<Scalar> d_ray_d_m = d_ray_d_q * d_q_d_m;
      d_ray_d_uv->col(0) = d_ray_d_m.col(0) / params_[0];
      d_ray_d_uv->col(1) = d_ray_d_m.col(1) / params_[1];
    }
    return true;
  }

 private:
  static Scalar tan_of(const Scalar& x) {
    using std::tan;
    return tan(x);
  }

  /// Near the axis, where atan2(s, z) / s comes from its Taylor series: z > 0
  /// and s = c r below kSmallAngle z. Every such point is valid.
  static bool near_axis(const Scalar& s2, const Scalar& z) {
    return z > Scalar(0) && s2 < Scalar(detail::kSmallAngle * detail::kSmallAngle) * z * z;
  }

  /// The validity predicate away from the axis: a direction (s > 0 or z > 0),
  /// finite, and a = atan2(s, z) below pi (not straight back). s is NaN or
  /// infinite where X is not finite or |X|^2 overflows.
  static bool valid_off_axis(const Scalar& s, const Scalar& z, const Scalar& a) {
    return (s > Scalar(0) || z > Scalar(0)) && detail::is_finite(s) && a < Scalar(kPi);
  }

  Params params_;
  Scalar c_;      // 2 tan(w / 2)
  Scalar inv_w_;  // 1 / w
};

}  // namespace conica
