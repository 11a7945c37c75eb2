// conica/models/ucmd.hpp — the Unified Camera Model with distortion (Mei and
// Rives, ICRA 2007): the paper's eq. 6, then eq. 7, then K (eq. 8); the
// 10-parameter "UCM-D" of Table II.
//
// Parameters: fu fv u0 v0 xi k1 k2 k3 k4 k5 — radial k1..k3, tangential k4, k5
// as eq. 7 writes them (OpenCV omnidir's p1, p2 are k4, k5).
//
// Validity: UCM's (ucm.hpp) and the radius on the normalised plane below the
// first fold of r D(r). Unprojection inverts eq. 7 by Newton's method to
// 1e-10 px (invalid if it does not converge), then lifts with UCM's closed form.
#pragma once

#include <array>
#include <cmath>
#include <string>

#include "conica/models/detail/intrinsics.hpp"
#include "conica/models/detail/radial_tangential.hpp"
#include "conica/models/ucm.hpp"
#include "conica/types.hpp"

namespace conica {

template <typename Scalar_ = double>
class UCMD {
 public:
  using Scalar = Scalar_;
  static constexpr int kNumParams = 10;
  static constexpr const char* kName = "ucmd";
  static constexpr const char* kClassName = "UCMD";
  static constexpr std::array<const char*, kNumParams> kParamNames = {"fu", "fv", "u0", "v0", "xi",
                                                                      "k1", "k2", "k3", "k4", "k5"};
  using Params = VecN<Scalar, kNumParams>;
  /// Closed bounds of each parameter for an optimiser (params_valid is the
  /// exact domain; bounds that params_valid excludes, such as fu = 0, are
  /// never reached by a converging solve).
  static constexpr std::array<double, kNumParams> kLowerBounds = {0,     0,     -kInf, -kInf, 0,
                                                                  -kInf, -kInf, -kInf, -kInf, -kInf};
  static constexpr std::array<double, kNumParams> kUpperBounds = {kInf, kInf, kInf, kInf, kInf,
                                                                  kInf, kInf, kInf, kInf, kInf};
  /// The shape a fit starts from when nothing is known: UCM's xi = 1 and no
  /// distortion.
  static constexpr std::array<double, kNumParams - 4> kNeutralShape = {1.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  /// Parameters a calibration holds fixed unless told otherwise: none.
  static constexpr std::array<const char*, 0> kDefaultFixed = {};
  /// Parameters a calibration holds at their start, in this order, when its
  /// solve does not converge: over a narrow field (the lens' r(theta) seen only
  /// near the axis) xi and k1 both set the theta^2 term of eq. 7's projection,
  /// and xi, the focal length and k1..k3 drift along a valley whose cost keeps
  /// falling by ~1e-5 px per hundred iterations. Held at UCM's xi, the rest
  /// is UCM with a distortion polynomial, and converges.
  static constexpr std::array<const char*, 1> kHeldIfUnobservable = {"xi"};
  /// The largest ray angle from the axis a fit to another camera uses: no cap.
  static constexpr double kMaxFitAngle = kPi;
  /// The start of a fit of this model to a solved EUCM camera: UCM's seed
  /// (ucm.hpp, section III) and no distortion.
  static VecN<double, kNumParams> seed_from_eucm(const VecN<double, 6>& eucm) {
    VecN<double, kNumParams> out;
    out << UCM<double>::seed_from_eucm(eucm), 0.0, 0.0, 0.0, 0.0, 0.0;
    return out;
  }

  explicit UCMD(const Params& params) : params_(params), sphere_(unit_ucm(params[4])), distortion_(coeffs(params)) {}
  const Params& params() const { return params_; }

  /// The largest r^2 on the unit UCM's normalised plane (before distortion) that projects validly.
  double fold_r2() const { return distortion_.fold_r2(); }
  /// The radial-tangential distortion (eq. 5, 7) and its inverse (the batch kernels use its constants).
  const detail::RadialTangential<Scalar>& distortion() const { return distortion_; }

  static bool params_valid(const Params& p, std::string* why = nullptr) {
    if (!detail::check_common_params(p, kParamNames, why)) return false;
    const double xi = detail::scalar_part(p[4]);
    if (!(xi >= 0.0)) return detail::domain_error(why, "xi", xi, ">= 0");
    return true;
  }

  bool valid(const Vec3<Scalar>& X) const {
    Vec2<Scalar> m;
    return sphere_.project(X, m) && distortion_.valid_r2(m.squaredNorm());
  }

  bool project(const Vec3<Scalar>& X, Vec2<Scalar>& uv, Mat23<Scalar>* d_uv_d_X = nullptr,
               Mat2N<Scalar, kNumParams>* d_uv_d_params = nullptr) const {
    Vec2<Scalar> m;  // eq. 6 on the normalised plane: UCM with K = I
    Mat23<Scalar> d_m_d_X;
    Mat2N<Scalar, 5> d_m_d_ucm;
    if (!sphere_.project(X, m, d_uv_d_X ? &d_m_d_X : nullptr, d_uv_d_params ? &d_m_d_ucm : nullptr) ||
        !distortion_.valid_r2(m.squaredNorm())) {
      uv.setConstant(detail::quiet_nan<Scalar>());
      return false;
    }
    Mat22<Scalar> d_md_d_m;
    Eigen::Matrix<Scalar, 2, 8> d_md_d_c;
    const Vec2<Scalar> md = distortion_.distort(m, (d_uv_d_X || d_uv_d_params) ? &d_md_d_m : nullptr,
                                                d_uv_d_params ? &d_md_d_c : nullptr);  // eq. 7
    uv = detail::pixel_from_normalized(params_, md);                                   // eq. 8
    if (d_uv_d_X) *d_uv_d_X = detail::scale_by_focal(params_, Mat23<Scalar>(d_md_d_m * d_m_d_X));
    if (d_uv_d_params) {
      Eigen::Matrix<Scalar, 2, kNumParams - 4> d_md_d_shape;
      d_md_d_shape.col(0) = d_md_d_m * d_m_d_ucm.col(4);  // xi
      for (int i = 1; i < kNumParams - 4; ++i) d_md_d_shape.col(i) = d_md_d_c.col(kCoeffOfParam[i - 1]);
      detail::fill_d_uv_d_params(params_, md, d_md_d_shape, *d_uv_d_params);
    }
    return true;
  }

  bool unproject(const Vec2<Scalar>& uv, Vec3<Scalar>& ray, Mat32<Scalar>* d_ray_d_uv = nullptr) const {
    Vec2<Scalar> m;  // eq. 7 inverted, then UCM's lift (K = I)
    Mat22<Scalar> d_m_d_uv;
    Mat32<Scalar> d_ray_d_m;
    if (!distortion_.undistort_pixel(params_, uv, m, d_ray_d_uv ? &d_m_d_uv : nullptr) ||
        !sphere_.unproject(m, ray, d_ray_d_uv ? &d_ray_d_m : nullptr)) {
      ray.setConstant(detail::quiet_nan<Scalar>());
      return false;
    }
    if (d_ray_d_uv) *d_ray_d_uv = d_ray_d_m * d_m_d_uv;
    return true;
  }

 private:
  // Where each of k1..k5 (params 5..9) sits among RadialTangential's
  // coefficients (k1..k6, p1, p2): no denominator, k4 = p1, k5 = p2.
  static constexpr std::array<int, 5> kCoeffOfParam = {0, 1, 2, 6, 7};

  static UCM<Scalar> unit_ucm(const Scalar& xi) {
    typename UCM<Scalar>::Params p;
    p << Scalar(1), Scalar(1), Scalar(0), Scalar(0), xi;
    return UCM<Scalar>(p);
  }
  static typename detail::RadialTangential<Scalar>::Coeffs coeffs(const Params& p) {
    typename detail::RadialTangential<Scalar>::Coeffs c;
    c.setZero();
    for (int i = 0; i < 5; ++i) c[kCoeffOfParam[i]] = p[5 + i];
    return c;
  }

  Params params_;
  UCM<Scalar> sphere_;
  detail::RadialTangential<Scalar> distortion_;
};

}  // namespace conica
