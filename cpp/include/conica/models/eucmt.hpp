// conica/models/eucmt.hpp — EUCM with two tangential (sensor-tilt) terms.
//
// EUCM's normalised point (models/eucm.hpp; Khomutenko et al., RA-L 2016,
// eq. 11 and 20) followed by a projective map of the normalised plane with two
// terms t1, t2, the model ccrs ships as `EUCMT` (its published projection; the
// parameters in its order, so values carry over):
//
//   d = sqrt(beta (x^2 + y^2) + z^2),  n = alpha d + (1 - alpha) z        (eq. 11, 20)
//   m = (x / n, y / n)                                                    (eq. 11)
//   D = 1 + t2 mx - t1 my
//   a = (mx - t1 t2 my) / D,  b = my / D,  p = K (a, b)                   (eq. 2)
//
// The map is the homography H = [1, -t1 t2, 0; 0, 1, 0; t2, -t1, 1] (det 1):
// the image of a sensor plane turned slightly about the two image axes, which
// moves the principal point's neighbourhood to first order as a decentred
// lens does. t1 = t2 = 0 is EUCM.
//
// Parameters: fu fv u0 v0 alpha beta t1 t2, with EUCM's alpha in [0, 1],
// beta > 0, and |t1|, |t2| <= 0.5 (a tilt far beyond any lens; the fits on
// real lenses give ~1e-3..1e-2).
//
// Validity (one predicate, `valid`): EUCM's (eta > 0 and its fold, eq. 39)
// and D > 0, the side of the tilted plane the camera looks at. Unprojection
// inverts H in closed form, (mx, my) = (a + t1 t2 b, b) / det with
// det = 1 - t2 a + t1 (1 - t2^2) b = 1 / D, valid where det > 0, then lifts m
// with EUCM's closed-form inverse (eq. 31, 37), valid where eq. 38 holds.
#pragma once

#include <array>
#include <cmath>
#include <string>

#include "conica/models/detail/intrinsics.hpp"
#include "conica/models/eucm.hpp"
#include "conica/types.hpp"

namespace conica {

template <typename Scalar_ = double>
class EUCMT {
 public:
  using Scalar = Scalar_;
  static constexpr int kNumParams = 8;
  static constexpr const char* kName = "eucmt";
  static constexpr const char* kClassName = "EUCMT";
  static constexpr std::array<const char*, kNumParams> kParamNames = {"fu",    "fv",   "u0", "v0",
                                                                      "alpha", "beta", "t1", "t2"};
  using Params = VecN<Scalar, kNumParams>;
  /// The largest |t1|, |t2| of the domain.
  static constexpr double kMaxTilt = 0.5;
  /// Closed bounds of each parameter for an optimiser (params_valid is the
  /// exact domain; bounds that params_valid excludes, such as fu = 0, are
  /// never reached by a converging solve).
  static constexpr std::array<double, kNumParams> kLowerBounds = {0, 0, -kInf, -kInf, 0, 0, -kMaxTilt, -kMaxTilt};
  static constexpr std::array<double, kNumParams> kUpperBounds = {kInf, kInf, kInf, kInf, 1, kInf, kMaxTilt, kMaxTilt};
  /// The shape a fit starts from when nothing is known: EUCM's (the parabola
  /// of eq. 26) and no tilt.
  static constexpr std::array<double, kNumParams - 4> kNeutralShape = {0.5, 1.0, 0.0, 0.0};
  /// Parameters a calibration holds fixed unless told otherwise: none.
  static constexpr std::array<const char*, 0> kDefaultFixed = {};
  /// Parameters held at their start (zero: EUCM) when the views do not
  /// determine them (the solve does not converge, or a term's standard
  /// deviation exceeds its value; conica.calib.seeds.undetermined): t1 and t2,
  /// which over a narrow or centred field trade off with the principal point
  /// (to first order both move the image of the axis' neighbourhood).
  static constexpr std::array<const char*, 2> kHeldIfUnobservable = {"t1", "t2"};
  /// The largest ray angle from the axis a fit to another camera uses: no cap.
  static constexpr double kMaxFitAngle = kPi;
  /// The start of a fit of this model to a solved EUCM camera: that camera
  /// itself, with t1 = t2 = 0 (EUCMT holds EUCM exactly).
  static VecN<double, kNumParams> seed_from_eucm(const VecN<double, 6>& eucm) {
    VecN<double, kNumParams> out;
    out << eucm, 0.0, 0.0;
    return out;
  }

  explicit EUCMT(const Params& params) : params_(params), surface_(unit_eucm(params[4], params[5])) {}
  const Params& params() const { return params_; }

  /// Parameter domain: EUCM's, and |t1|, |t2| <= kMaxTilt.
  static bool params_valid(const Params& p, std::string* why = nullptr) {
    if (!detail::check_common_params(p, kParamNames, why)) return false;
    typename EUCM<Scalar>::Params eucm = p.template head<6>();
    if (!EUCM<Scalar>::params_valid(eucm, why)) return false;
    for (int i = 6; i < 8; ++i) {
      const double t = detail::scalar_part(p[i]);
      if (!(std::abs(t) <= kMaxTilt)) return detail::domain_error(why, kParamNames[i], t, "in [-0.5, 0.5]");
    }
    return true;
  }

  /// The validity predicate of the projection (see the header comment).
  bool valid(const Vec3<Scalar>& X) const {
    Vec2<Scalar> m;
    return surface_.project(X, m) && tilt_denominator(m) > Scalar(0);
  }

  /// Projects X: EUCM's m (eq. 11), then the tilt map. The Jacobians are the
  /// chain rule through EUCM's (eq. 49-50), computed only when asked.
  bool project(const Vec3<Scalar>& X, Vec2<Scalar>& uv, Mat23<Scalar>* d_uv_d_X = nullptr,
               Mat2N<Scalar, kNumParams>* d_uv_d_params = nullptr) const {
    const Scalar t1 = params_[6], t2 = params_[7];
    Vec2<Scalar> m;  // EUCM with K = I
    Mat23<Scalar> d_m_d_X;
    Mat2N<Scalar, 6> d_m_d_eucm;
    if (!surface_.project(X, m, d_uv_d_X ? &d_m_d_X : nullptr, d_uv_d_params ? &d_m_d_eucm : nullptr)) {
      uv.setConstant(detail::quiet_nan<Scalar>());
      return false;
    }
    const Scalar D = tilt_denominator(m);
    if (!(D > Scalar(0))) {
      uv.setConstant(detail::quiet_nan<Scalar>());
      return false;
    }
    const Vec2<Scalar> n((m[0] - t1 * t2 * m[1]) / D, m[1] / D);
    uv = detail::pixel_from_normalized(params_, n);
    if (!d_uv_d_X && !d_uv_d_params) return true;
    // dn/dm, from D n = (mx - t1 t2 my, my) with dD/dm = (t2, -t1).
    Mat22<Scalar> d_n_d_m;
    d_n_d_m << (Scalar(1) - t2 * n[0]) / D, t1 * (n[0] - t2) / D,  //
        -t2 * n[1] / D, (Scalar(1) + t1 * n[1]) / D;
    if (d_uv_d_X) *d_uv_d_X = detail::scale_by_focal(params_, Mat23<Scalar>(d_n_d_m * d_m_d_X));
    if (d_uv_d_params) {
      // Columns alpha, beta through m; t1, t2 from D n with dD/dt1 = -my, dD/dt2 = mx.
      Eigen::Matrix<Scalar, 2, kNumParams - 4> d_n_d_shape;
      d_n_d_shape.template leftCols<2>() = d_n_d_m * d_m_d_eucm.template rightCols<2>();
      d_n_d_shape.col(2) << m[1] * (n[0] - t2) / D, n[1] * m[1] / D;
      d_n_d_shape.col(3) << -(t1 * m[1] + n[0] * m[0]) / D, -n[1] * m[0] / D;
      detail::fill_d_uv_d_params(params_, n, d_n_d_shape, *d_uv_d_params);
    }
    return true;
  }

  /// Unit ray through pixel uv: the tilt map inverted in closed form, then
  /// EUCM's closed-form inverse (eq. 31, 37).
  bool unproject(const Vec2<Scalar>& uv, Vec3<Scalar>& ray, Mat32<Scalar>* d_ray_d_uv = nullptr) const {
    const Scalar t1 = params_[6], t2 = params_[7];
    const Vec2<Scalar> n = detail::normalized_from_pixel(params_, uv);
    // a D = mx - t1 t2 my and b D = my with D = 1 + t2 mx - t1 my are linear in m:
    //   [1 - t2 a, t1 (a - t2); -t2 b, 1 + t1 b] m = (a, b),
    // whose determinant is det = 1 - t2 a + t1 (1 - t2^2) b, and Cramer's rule
    // gives m = (a + t1 t2 b, b) / det; then D = 1 / det, so D > 0 is det > 0.
    const Scalar det = Scalar(1) - t2 * n[0] + t1 * (Scalar(1) - t2 * t2) * n[1];
    if (!(det > Scalar(0) && detail::is_finite(det))) {
      ray.setConstant(detail::quiet_nan<Scalar>());
      return false;
    }
    const Vec2<Scalar> m((n[0] + t1 * t2 * n[1]) / det, n[1] / det);
    Mat32<Scalar> d_ray_d_m;
    if (!surface_.unproject(m, ray, d_ray_d_uv ? &d_ray_d_m : nullptr)) {
      ray.setConstant(detail::quiet_nan<Scalar>());
      return false;
    }
    if (d_ray_d_uv) {
      // dm/dn from m det = (a + t1 t2 b, b) with ddet/dn = (-t2, t1 (1 - t2^2)), then dn/duv = diag(1/fu, 1/fv).
      const Scalar ddet_db = t1 * (Scalar(1) - t2 * t2);
      Mat22<Scalar> d_m_d_uv;
      d_m_d_uv << (Scalar(1) + t2 * m[0]) / (det * params_[0]), (t1 * t2 - m[0] * ddet_db) / (det * params_[1]),  //
          t2 * m[1] / (det * params_[0]), (Scalar(1) - m[1] * ddet_db) / (det * params_[1]);
      *d_ray_d_uv = d_ray_d_m * d_m_d_uv;
    }
    return true;
  }

 private:
  static EUCM<Scalar> unit_eucm(const Scalar& alpha, const Scalar& beta) {
    typename EUCM<Scalar>::Params p;
    p << Scalar(1), Scalar(1), Scalar(0), Scalar(0), alpha, beta;
    return EUCM<Scalar>(p);
  }
  /// D = 1 + t2 mx - t1 my of EUCM's normalised point m.
  Scalar tilt_denominator(const Vec2<Scalar>& m) const { return Scalar(1) + params_[7] * m[0] - params_[6] * m[1]; }

  Params params_;
  EUCM<Scalar> surface_;  // EUCM with K = I: m of eq. 11
};

}  // namespace conica
