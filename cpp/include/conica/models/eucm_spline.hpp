// conica/models/eucm_spline.hpp — EUCM with a smooth correction field: the
// flexible model beside the parametric ones.
//
// The closed-form EUCM (models/eucm.hpp, eq. 11) carries the lens; a cubic
// B-spline surface over the ray's direction adds what no six parameters can
// express (a decentred element, a tilted sensor, the higher-order terms of a
// real lens):
//
//   p = f_EUCM(X) + d(s) - d(0),   s = 2 (x, y) / (|X| + z),
//
// s being the stereographic coordinates of the direction (|s| = 2 tan(theta / 2),
// theta the ray's angle from the axis), and d = (d_u, d_v) in pixels, two
// B-spline surfaces on a G x G grid of control values over the square
// |s_x|, |s_y| <= R = 2 tan(theta_max / 2) (detail/bspline.hpp). The field's
// grid is fixed by the direction alone, not by the intrinsics (as mrcal's
// splined stereographic model), so a control value means the same part of
// the field in every solve. The field is anchored at the axis (d(0) is
// subtracted), so that the optical axis still meets the image at (u0, v0) and
// a constant field, which u0 v0 already are, is not a second parameter.
//
// Parameters: fu fv u0 v0 alpha beta (EUCM's), theta_max, then the control
// values du_I_J (I the column along s_x, J the row along s_y, 0..G-1) and
// dv_I_J. theta_max is the field the data cover: a calibration sets it from
// its corners and holds it (kDefaultFixed); its Jacobian column is exact all
// the same.
//
// Validity (one predicate, `valid`): EUCM's, and theta <= theta_max (|s| <= R,
// the grid's inscribed disc): the model says nothing where no data constrained
// it. Unprojection is Newton's method on the EUCM pixel q with
// q + d(s(f_EUCM^-1(q))) = p, each step inverting EUCM in closed form
// (eq. 37-39); the ray must then be valid.
//
// Many parameters trade with each other (a constant field against u0 v0, a
// radial one against fu fv alpha beta) and a control value no corner reaches
// is free: a calibration adds prior_residuals, a curvature penalty that
// extends the field smoothly where the data stop and a weak pull of every
// control value towards zero that leaves EUCM to carry the lens.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <string>
#include <type_traits>
#include <utility>

#include "conica/models/detail/bspline.hpp"
#include "conica/models/detail/iterative.hpp"
#include "conica/models/eucm.hpp"
#include "conica/types.hpp"

namespace conica {
namespace detail {

/// The names du_I_J and dv_I_J of a G x G grid's control values.
template <int G>
struct SplineNameText {
  static_assert(G <= 100, "two digits per grid index");
  char text[2 * G * G][9] = {};
};

template <int G>
constexpr SplineNameText<G> spline_name_text() {
  SplineNameText<G> names{};
  for (int k = 0; k < 2 * G * G; ++k) {
    const int channel = k / (G * G), i = (k / G) % G, j = k % G;
    char* p = names.text[k];
    int n = 0;
    p[n++] = 'd';
    p[n++] = channel == 0 ? 'u' : 'v';
    p[n++] = '_';
    if (i >= 10) p[n++] = static_cast<char>('0' + i / 10);
    p[n++] = static_cast<char>('0' + i % 10);
    p[n++] = '_';
    if (j >= 10) p[n++] = static_cast<char>('0' + j / 10);
    p[n++] = static_cast<char>('0' + j % 10);
  }
  return names;
}

template <int G>
inline constexpr SplineNameText<G> kSplineNameText = spline_name_text<G>();

}  // namespace detail

template <typename Scalar_ = double>
class SplinedEUCM {
 public:
  using Scalar = Scalar_;
  /// Control values per axis: 9 spline segments across the field, about 20
  /// degrees each at the centre of a 190 degree lens.
  static constexpr int kGrid = 12;
  static constexpr int kNumCoefficients = 2 * kGrid * kGrid;
  static constexpr int kThetaMax = 6, kFirstCoefficient = 7;
  static constexpr int kNumParams = kFirstCoefficient + kNumCoefficients;
  static constexpr const char* kName = "eucm_spline";
  static constexpr const char* kClassName = "SplinedEUCM";
  static constexpr std::array<const char*, kNumParams> kParamNames = [] {
    std::array<const char*, kNumParams> names{"fu", "fv", "u0", "v0", "alpha", "beta", "theta_max"};
    for (int k = 0; k < kNumCoefficients; ++k) names[kFirstCoefficient + k] = detail::kSplineNameText<kGrid>.text[k];
    return names;
  }();
  using Params = VecN<Scalar, kNumParams>;
  /// theta_max below pi (the field's square stays finite); the rest as EUCM,
  /// control values unbounded.
  static constexpr double kLargestThetaMax = 3.0;
  static constexpr std::array<double, kNumParams> kLowerBounds = [] {
    std::array<double, kNumParams> b{0, 0, -kInf, -kInf, 0, 0, 0};
    for (int k = kFirstCoefficient; k < kNumParams; ++k) b[k] = -kInf;
    return b;
  }();
  static constexpr std::array<double, kNumParams> kUpperBounds = [] {
    std::array<double, kNumParams> b{kInf, kInf, kInf, kInf, 1, kInf, kLargestThetaMax};
    for (int k = kFirstCoefficient; k < kNumParams; ++k) b[k] = kInf;
    return b;
  }();
  /// EUCM's neutral shape, a 180 degree field and no correction.
  static constexpr std::array<double, kNumParams - 4> kNeutralShape = [] {
    std::array<double, kNumParams - 4> s{0.5, 1.0, kPi / 2};
    for (int k = kFirstCoefficient - 4; k < kNumParams - 4; ++k) s[k] = 0.0;
    return s;
  }();
  /// The field is the data's: a calibration sets theta_max and holds it.
  static constexpr std::array<const char*, 1> kDefaultFixed = {"theta_max"};
  static constexpr std::array<const char*, 0> kHeldIfUnobservable = {};
  static constexpr double kMaxFitAngle = kLargestThetaMax;
  /// The start of a fit to a solved EUCM camera: that camera itself (the
  /// model contains it), a 180 degree field and no correction.
  static VecN<double, kNumParams> seed_from_eucm(const VecN<double, 6>& eucm) {
    VecN<double, kNumParams> p = VecN<double, kNumParams>::Zero();
    p.template head<6>() = eucm;
    p[kThetaMax] = kPi / 2;
    return p;
  }

  /// The calibration's prior on the field (header comment), in pixels: for
  /// each channel, kCurvatureWeight times the second difference of the control
  /// values along each axis at every interior value, and kMagnitudeWeight
  /// times every value. Chosen on two lenses (docs/calibration.md, "The
  /// splined model"). On the contiguous halves of
  /// opencv_fisheye_stereo_jy/left their projection difference, median (95th
  /// percentile) over the covered region, was 1.77 (2.84) px with weights 1
  /// and 0.01, 0.72-0.80 px with 0.3 and 0.001 or with 0.1 and 0.1, 0.26
  /// (1.09) px with 0.1 and 0.01, 0.25 (1.10) px with these, and 0.21-0.25
  /// px with weaker ones, whose field grows to 11-12 px of a trade with
  /// EUCM's parameters and takes up to 4x as long to solve. On 40 renders
  /// through a KB4 lens EUCM cannot follow
  /// (benchmarks/flexible_model_renders.py) the median difference from the
  /// truth was 0.80 px with 0.1 and 0.01, 0.33 px with these (EUCM: 2.38).
  static constexpr double kCurvatureWeight = 0.03, kMagnitudeWeight = 0.01;
  static constexpr int kNumPriorResiduals = 2 * (2 * (kGrid - 2) * kGrid + kGrid * kGrid);
  /// The prior's residuals at `params` and, when asked, their Jacobian
  /// (kNumPriorResiduals x kNumParams, row-major; constant: the prior is linear).
  static void prior_residuals(const double* params, double* residuals, double* jacobian = nullptr) {
    if (jacobian) std::fill(jacobian, jacobian + kNumPriorResiduals * kNumParams, 0.0);
    int row = 0;
    const auto add = [&](std::initializer_list<std::pair<int, double>> terms) {
      double r = 0;
      for (const auto& [k, w] : terms) {
        r += w * params[kFirstCoefficient + k];
        if (jacobian) jacobian[row * kNumParams + kFirstCoefficient + k] = w;
      }
      residuals[row++] = r;
    };
    for (int channel = 0; channel < 2; ++channel) {
      const int c = channel * kGrid * kGrid;
      for (int i = 0; i < kGrid; ++i) {
        for (int j = 0; j < kGrid; ++j) {
          const int k = c + i * kGrid + j;
          const double w = kCurvatureWeight;
          if (i > 0 && i < kGrid - 1) add({{k - kGrid, w}, {k, -2 * w}, {k + kGrid, w}});
          if (j > 0 && j < kGrid - 1) add({{k - 1, w}, {k, -2 * w}, {k + 1, w}});
          add({{k, kMagnitudeWeight}});
        }
      }
    }
  }

  explicit SplinedEUCM(const Params& params)
      : params_(params),
        core_(params.template head<6>()),
        R_(Scalar(2) * tan_of_half(params[kThetaMax])),
        axis_field_(field(Vec2<Scalar>::Zero())),
        axis_(axis_field_.value) {}
  const Params& params() const { return params_; }

  /// EUCM's domain, and theta_max in (0, kLargestThetaMax].
  static bool params_valid(const Params& p, std::string* why = nullptr) {
    if (!detail::check_common_params(p, kParamNames, why)) return false;
    if (!EUCM<Scalar>::params_valid(p.template head<6>(), why)) return false;
    const double theta_max = detail::scalar_part(p[kThetaMax]);
    if (!(theta_max > 0.0 && theta_max <= kLargestThetaMax))
      return detail::domain_error(why, "theta_max", theta_max, "in (0, 3]");
    return true;
  }

  /// The validity predicate of the projection (see the header comment).
  bool valid(const Vec3<Scalar>& X) const {
    Vec2<Scalar> s;
    return core_.valid(X) && in_field(X, s);
  }

  /// Projects X: f_EUCM(X) + d(s). Jacobians are computed only when asked.
  bool project(const Vec3<Scalar>& X, Vec2<Scalar>& uv, Mat23<Scalar>* d_uv_d_X = nullptr,
               Mat2N<Scalar, kNumParams>* d_uv_d_params = nullptr) const {
    Vec2<Scalar> s;
    Mat23<Scalar> d_core_d_X;
    Mat2N<Scalar, 6> d_core_d_params;
    if (!in_field(X, s) ||
        !core_.project(X, uv, d_uv_d_X ? &d_core_d_X : nullptr, d_uv_d_params ? &d_core_d_params : nullptr)) {
      uv.setConstant(detail::quiet_nan<Scalar>());
      return false;
    }
    const Field f = field(s);
    uv += f.value - axis_;
    if (d_uv_d_X) *d_uv_d_X = d_core_d_X + f.d_ds * d_s_d_X(X);
    if (d_uv_d_params) {
      d_uv_d_params->setZero();
      d_uv_d_params->template leftCols<6>() = d_core_d_params;
      // dR / d theta_max = 1 / cos^2(theta_max / 2) = 1 + R^2 / 4.
      d_uv_d_params->col(kThetaMax) = f.d_dR * (Scalar(1) + R_ * R_ / Scalar(4));
      add_basis(f, Scalar(1), *d_uv_d_params);
      add_basis(axis_field_, Scalar(-1), *d_uv_d_params);
    }
    return true;
  }

  /// Unit ray through pixel uv: Newton's method on the EUCM pixel q (header comment).
  bool unproject(const Vec2<Scalar>& uv, Vec3<Scalar>& ray, Mat32<Scalar>* d_ray_d_uv = nullptr) const {
    constexpr int kMaxIterations = 30, kMaxHalvings = 20;
    const double tol = detail::normalized_tolerance<Scalar>(1.0, detail::scalar_part(uv.cwiseAbs().maxCoeff()));
    Vec2<Scalar> q = uv, residual;
    Mat32<Scalar> d_ray_d_q;
    Mat22<Scalar> d_residual_d_q;
    bool converged = false;
    if (!residual_at(q, uv, ray, residual, d_ray_d_q, d_residual_d_q)) return invalid_ray(ray);
    for (int it = 0; it < kMaxIterations; ++it) {
      const double error = detail::scalar_part(residual.norm());
      if (error <= tol) {
        converged = true;
        break;
      }
      const Vec2<Scalar> step = -solve22(d_residual_d_q, residual);
      Scalar scale(1);
      Vec2<Scalar> next_q, next_residual;
      Vec3<Scalar> next_ray;
      Mat32<Scalar> next_d_ray;
      Mat22<Scalar> next_d_residual;
      bool taken = false;
      for (int h = 0; h < kMaxHalvings && !taken; ++h, scale = scale / Scalar(2)) {
        next_q = q + scale * step;
        taken = residual_at(next_q, uv, next_ray, next_residual, next_d_ray, next_d_residual) &&
                detail::scalar_part(next_residual.norm()) < error;
      }
      if (!taken) break;
      q = next_q, residual = next_residual, ray = next_ray, d_ray_d_q = next_d_ray, d_residual_d_q = next_d_residual;
    }
    if (!converged) return invalid_ray(ray);
    if constexpr (!std::is_floating_point_v<Scalar>) {
      // A Jet's derivatives come from one Newton step from the solution's
      // value alone, d q = -(d residual / d q)^-1 d residual (the implicit
      // function), not from the iterates' history, whose cancellation leaves
      // rounding; in floating point the step would move q by less than the tolerance.
      const Vec2<Scalar> at(Scalar(detail::scalar_part(q[0])), Scalar(detail::scalar_part(q[1])));
      if (!residual_at(at, uv, ray, residual, d_ray_d_q, d_residual_d_q)) return invalid_ray(ray);
      const Vec2<Scalar> next_q = at - solve22(d_residual_d_q, residual);
      if (!residual_at(next_q, uv, ray, residual, d_ray_d_q, d_residual_d_q)) return invalid_ray(ray);
    }
    if (!valid(ray)) return invalid_ray(ray);
    // uv = q + d(q), so d q / d uv = (d residual / d q)^-1 at the solution.
    if (d_ray_d_uv) *d_ray_d_uv = d_ray_d_q * inverse22(d_residual_d_q);
    return true;
  }

 private:
  struct Field {
    Vec2<Scalar> value, d_dR;
    Mat22<Scalar> d_ds;
    detail::AxisSpan<Scalar, kGrid> x, y;
  };

  static Scalar tan_of_half(const Scalar& theta) {
    using std::tan;
    return tan(theta / Scalar(2));
  }

  /// The stereographic coordinates s of X's direction, and whether theta <= theta_max.
  bool in_field(const Vec3<Scalar>& X, Vec2<Scalar>& s) const {
    using std::sqrt;
    const Scalar w = sqrt(X.squaredNorm()) + X[2];
    if (!(w > Scalar(0) && detail::is_finite(w))) return false;
    s = Scalar(2) * X.template head<2>() / w;
    return s.squaredNorm() <= R_ * R_;
  }

  /// d s / d X with s = 2 (x, y) / w, w = |X| + z: d w / d X = X / |X| + e_z.
  static Mat23<Scalar> d_s_d_X(const Vec3<Scalar>& X) {
    using std::sqrt;
    const Scalar n = sqrt(X.squaredNorm()), w = n + X[2];
    const Vec3<Scalar> dw = X / n + Vec3<Scalar>(Scalar(0), Scalar(0), Scalar(1));
    Mat23<Scalar> d;
    d.row(0) = -Scalar(2) * X[0] / (w * w) * dw.transpose();
    d.row(1) = -Scalar(2) * X[1] / (w * w) * dw.transpose();
    d(0, 0) += Scalar(2) / w;
    d(1, 1) += Scalar(2) / w;
    return d;
  }

  /// d(s) and its derivatives with respect to s and R.
  Field field(const Vec2<Scalar>& s) const {
    Field f;
    f.x = detail::axis_span<kGrid>(s[0], R_);
    f.y = detail::axis_span<kGrid>(s[1], R_);
    f.value.setZero();
    f.d_ds.setZero();
    for (int channel = 0; channel < 2; ++channel) {
      const Scalar* c = params_.data() + kFirstCoefficient + channel * kGrid * kGrid;
      Scalar value(0), d_dtx(0), d_dty(0);
      for (int a = 0; a < 4; ++a) {
        for (int b = 0; b < 4; ++b) {
          const Scalar& ck = c[(f.x.first + a) * kGrid + f.y.first + b];
          value += f.x.basis.value[a] * f.y.basis.value[b] * ck;
          d_dtx += f.x.basis.slope[a] * f.y.basis.value[b] * ck;
          d_dty += f.x.basis.value[a] * f.y.basis.slope[b] * ck;
        }
      }
      f.value[channel] = value;
      f.d_ds(channel, 0) = d_dtx * f.x.dt_ds;
      f.d_ds(channel, 1) = d_dty * f.y.dt_ds;
      f.d_dR[channel] = d_dtx * f.x.dt_dR + d_dty * f.y.dt_dR;
    }
    return f;
  }

  /// At the EUCM pixel q: the ray f_EUCM^-1(q), residual q + d(s(ray)) - uv
  /// and its Jacobians; false where EUCM does not unproject q.
  bool residual_at(const Vec2<Scalar>& q, const Vec2<Scalar>& uv, Vec3<Scalar>& ray, Vec2<Scalar>& residual,
                   Mat32<Scalar>& d_ray_d_q, Mat22<Scalar>& d_residual_d_q) const {
    if (!core_.unproject(q, ray, &d_ray_d_q)) return false;
    using std::sqrt;
    const Scalar w = Scalar(1) + ray[2];
    if (!(w > Scalar(0))) return false;
    const Field f = field(Vec2<Scalar>(Scalar(2) * ray[0] / w, Scalar(2) * ray[1] / w));
    residual = q + f.value - axis_ - uv;
    d_residual_d_q = Mat22<Scalar>::Identity() + f.d_ds * d_s_d_X(ray) * d_ray_d_q;
    return true;
  }

  /// Adds sign times the basis weights of f's 16 control values to their columns.
  static void add_basis(const Field& f, const Scalar& sign, Mat2N<Scalar, kNumParams>& d_uv_d_params) {
    for (int a = 0; a < 4; ++a) {
      for (int b = 0; b < 4; ++b) {
        const int k = (f.x.first + a) * kGrid + f.y.first + b;
        const Scalar w = sign * f.x.basis.value[a] * f.y.basis.value[b];
        d_uv_d_params(0, kFirstCoefficient + k) += w;
        d_uv_d_params(1, kFirstCoefficient + kGrid * kGrid + k) += w;
      }
    }
  }

  static Mat22<Scalar> inverse22(const Mat22<Scalar>& m) {
    const Scalar det = m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0);
    Mat22<Scalar> inv;
    inv << m(1, 1) / det, -m(0, 1) / det, -m(1, 0) / det, m(0, 0) / det;
    return inv;
  }
  static Vec2<Scalar> solve22(const Mat22<Scalar>& m, const Vec2<Scalar>& r) { return inverse22(m) * r; }

  static bool invalid_ray(Vec3<Scalar>& ray) {
    ray.setConstant(detail::quiet_nan<Scalar>());
    return false;
  }

  Params params_;
  EUCM<Scalar> core_;
  Scalar R_;
  Field axis_field_;   ///< d at s = 0 (its grid position does not depend on R)
  Vec2<Scalar> axis_;  ///< d(0), subtracted: the axis meets the image at (u0, v0)
};

}  // namespace conica
