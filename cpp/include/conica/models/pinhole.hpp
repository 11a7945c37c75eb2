// conica/models/pinhole.hpp — the pinhole camera with OpenCV's distortion
// (the paper's eq. 1-5): rational radial k1..k6 and tangential p1, p2.
// All-zero distortion is the plain pinhole of eq. 1.
//
// Parameters (OpenCV's order): fu fv u0 v0 k1 k2 p1 p2 k3 k4 k5 k6.
//
//   m = (x / z, y / z)                                  (eq. 3)
//   md = D(r) m + delta(m)   (detail/radial_tangential.hpp, eq. 4-5)
//   p = K md                                            (eq. 2)
//
// Validity: z > 0 and r^2 below the first fold of r D(r). Unprojection is
// Newton's method to 1e-10 px, reported as invalid if it does not converge.
#pragma once

#include <array>
#include <cmath>
#include <string>

#include "conica/models/detail/intrinsics.hpp"
#include "conica/models/detail/radial_tangential.hpp"
#include "conica/types.hpp"

namespace conica {

template <typename Scalar_ = double>
class Pinhole {
 public:
  using Scalar = Scalar_;
  static constexpr int kNumParams = 12;
  static constexpr const char* kName = "pinhole";
  static constexpr const char* kClassName = "Pinhole";
  static constexpr std::array<const char*, kNumParams> kParamNames = {"fu", "fv", "u0", "v0", "k1", "k2",
                                                                      "p1", "p2", "k3", "k4", "k5", "k6"};
  using Params = VecN<Scalar, kNumParams>;
  /// Closed bounds of each parameter for an optimiser (params_valid is the
  /// exact domain; bounds that params_valid excludes, such as fu = 0, are
  /// never reached by a converging solve).
  static constexpr std::array<double, kNumParams> kLowerBounds = {0,     0,     -kInf, -kInf, -kInf, -kInf,
                                                                  -kInf, -kInf, -kInf, -kInf, -kInf, -kInf};
  static constexpr std::array<double, kNumParams> kUpperBounds = {kInf, kInf, kInf, kInf, kInf, kInf,
                                                                  kInf, kInf, kInf, kInf, kInf, kInf};
  /// The shape a fit starts from when nothing is known: no distortion, the
  /// plain pinhole of eq. 1.
  static constexpr std::array<double, kNumParams - 4> kNeutralShape = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  /// Parameters a calibration holds fixed unless told otherwise: the rational
  /// denominator k4 k5 k6 of eq. 5, as OpenCV does without CALIB_RATIONAL_MODEL.
  static constexpr std::array<const char*, 3> kDefaultFixed = {"k4", "k5", "k6"};
  /// Parameters held at their start when the solve does not converge: none
  /// (every solve on the real and synthetic sets converged).
  static constexpr std::array<const char*, 0> kHeldIfUnobservable = {};
  /// The largest ray angle from the axis a fit to another camera uses: a
  /// pinhole sees less than 90 deg, and near 90 deg its pixels run off to
  /// infinity, so 75 deg.
  static constexpr double kMaxFitAngle = 75.0 * (kPi / 180.0);
  /// The start of a fit of this model to a solved EUCM camera: its fu fv u0 v0
  /// and no distortion.
  static VecN<double, kNumParams> seed_from_eucm(const VecN<double, 6>& eucm) {
    return detail::eucm_intrinsics_and<kNumParams>(eucm, kNeutralShape);
  }

  explicit Pinhole(const Params& params) : params_(params), distortion_(coeffs(params)) {}
  const Params& params() const { return params_; }

  static bool params_valid(const Params& p, std::string* why = nullptr) {
    return detail::check_common_params(p, kParamNames, why);
  }

  /// The largest r^2 = (x^2 + y^2) / z^2 that projects validly.
  double fold_r2() const { return distortion_.fold_r2(); }
  /// The radial-tangential distortion (eq. 5, 7) and its inverse (the batch kernels use its constants).
  const detail::RadialTangential<Scalar>& distortion() const { return distortion_; }

  bool valid(const Vec3<Scalar>& X) const {
    return X[2] > Scalar(0) && distortion_.valid_r2((X[0] * X[0] + X[1] * X[1]) / (X[2] * X[2]));
  }

  bool project(const Vec3<Scalar>& X, Vec2<Scalar>& uv, Mat23<Scalar>* d_uv_d_X = nullptr,
               Mat2N<Scalar, kNumParams>* d_uv_d_params = nullptr) const {
    if (!valid(X)) {
      uv.setConstant(detail::quiet_nan<Scalar>());
      return false;
    }
    const Scalar iz = Scalar(1) / X[2];
    const Vec2<Scalar> m(X[0] * iz, X[1] * iz);  // eq. 3
    Mat22<Scalar> d_md_d_m;
    Eigen::Matrix<Scalar, 2, 8> d_md_d_c;
    const Vec2<Scalar> md = distortion_.distort(m, d_uv_d_X ? &d_md_d_m : nullptr, d_uv_d_params ? &d_md_d_c : nullptr);
    uv = detail::pixel_from_normalized(params_, md);
    if (d_uv_d_X) {
      Mat23<Scalar> d_m_d_X;
      d_m_d_X << iz, Scalar(0), -m[0] * iz,  //
          Scalar(0), iz, -m[1] * iz;
      *d_uv_d_X = detail::scale_by_focal(params_, Mat23<Scalar>(d_md_d_m * d_m_d_X));
    }
    if (d_uv_d_params) {
      Eigen::Matrix<Scalar, 2, kNumParams - 4> d_md_d_shape;
      for (int i = 0; i < kNumParams - 4; ++i) d_md_d_shape.col(i) = d_md_d_c.col(kCoeffOfParam[i]);
      detail::fill_d_uv_d_params(params_, md, d_md_d_shape, *d_uv_d_params);
    }
    return true;
  }

  bool unproject(const Vec2<Scalar>& uv, Vec3<Scalar>& ray, Mat32<Scalar>* d_ray_d_uv = nullptr) const {
    Vec2<Scalar> m;  // eq. 4-5 inverted
    Mat22<Scalar> d_m_d_uv;
    if (!distortion_.undistort_pixel(params_, uv, m, d_ray_d_uv ? &d_m_d_uv : nullptr)) {
      ray.setConstant(detail::quiet_nan<Scalar>());
      return false;
    }
    Eigen::Matrix<Scalar, 3, 3> d_ray_d_p;
    ray = detail::normalized(Vec3<Scalar>(m[0], m[1], Scalar(1)), d_ray_d_uv ? &d_ray_d_p : nullptr);
    if (d_ray_d_uv) *d_ray_d_uv = d_ray_d_p.template leftCols<2>() * d_m_d_uv;
    return true;
  }

 private:
  // Where each of params 4..11 (k1 k2 p1 p2 k3 k4 k5 k6) sits among the
  // coefficients of RadialTangential (k1..k6, p1, p2).
  static constexpr std::array<int, kNumParams - 4> kCoeffOfParam = {0, 1, 6, 7, 2, 3, 4, 5};

  static typename detail::RadialTangential<Scalar>::Coeffs coeffs(const Params& p) {
    typename detail::RadialTangential<Scalar>::Coeffs c;
    for (int i = 0; i < kNumParams - 4; ++i) c[kCoeffOfParam[i]] = p[4 + i];
    return c;
  }

  Params params_;
  detail::RadialTangential<Scalar> distortion_;
};

}  // namespace conica
