// cpp/tests/test_support.hpp — what the property tests share: the typed-test
// list generated from the registry, model construction from a Sample, seeded
// sampling of directions and pixels, the geometry of meridians, and the named
// tolerances of the round trips.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <ostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "conica/conica.hpp"
#include "model_samples.hpp"
#include "typed_models.hpp"

namespace conica_test {

using Vec2d = Eigen::Vector2d;
using Vec3d = Eigen::Vector3d;

using conica_test::ModelTypes;

using conica_test::ModelName;

using conica::WithScalar;

/// The parameters of a sample in the scalar type of Model.
template <typename Model>
typename Model::Params params_of(const Sample& s) {
  using S = typename Model::Scalar;
  typename Model::Params p;
  EXPECT_EQ(s.params.size(), static_cast<std::size_t>(Model::kNumParams)) << s.name;
  for (int i = 0; i < Model::kNumParams; ++i) p[i] = S(s.params[i]);
  return p;
}

template <typename Model>
Model make_model(const Sample& s) {
  return Model(params_of<Model>(s));
}

/// Every random generator in the suite starts from this seed.
inline constexpr std::uint64_t kSeed = 0x20160bad5eedULL;

constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A direction uniformly distributed on the unit sphere.
inline Vec3d random_direction(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  Vec3d d;
  do {
    d = Vec3d(normal(rng), normal(rng), normal(rng));
  } while (d.norm() < 1e-6);
  return d.normalized();
}

/// `n` seeded directions on the whole sphere.
inline std::vector<Vec3d> sphere_directions(int n) {
  std::mt19937_64 rng(kSeed);
  std::vector<Vec3d> out(n);
  for (auto& d : out) d = random_direction(rng);
  return out;
}

/// `n` seeded pixels uniform over the image and the same again beyond each
/// border: [-w/2, 3w/2) x [-h/2, 3h/2).
inline std::vector<Vec2d> pixels_over_and_beyond(const Sample& s, int n) {
  std::mt19937_64 rng(kSeed + 1);
  std::uniform_real_distribution<double> u(-0.5 * s.width, 1.5 * s.width), v(-0.5 * s.height, 1.5 * s.height);
  std::vector<Vec2d> out(n);
  for (auto& p : out) p = Vec2d(u(rng), v(rng));
  return out;
}

/// The unit direction at angle theta from the optical axis, azimuth phi.
inline Vec3d meridian_point(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

/// Angle between two directions, accurate also for tiny angles.
inline double angle_between(const Vec3d& a, const Vec3d& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

/// The parts streamed into one string, numbers in full precision.
template <typename... Parts>
std::string text(const Parts&... parts) {
  std::ostringstream s;
  s.precision(17);
  (s << ... << parts);
  return s.str();
}

/// Matrices on one line, rows separated by "; ".
inline const Eigen::IOFormat kOneLine(17, Eigen::DontAlignCols, " ", "; ");

/// A vector as "x y z" in full precision, for messages.
template <typename Derived>
std::string str(const Eigen::MatrixBase<Derived>& v) {
  return text(v.transpose().format(kOneLine));
}

/// The points where a property fails: how many, and the first few in full
/// precision, so that a failure names its model, parameters and point.
struct Failures {
  static constexpr int kKept = 3;
  int count = 0;
  std::string examples;
  template <typename... Parts>
  void add(const Parts&... parts) {
    if (count++ < kKept) examples += "\n    " + text(parts...);
  }
};
inline std::ostream& operator<<(std::ostream& out, const Failures& f) {
  return out << f.count << " failure(s), the first:" << f.examples;
}

inline bool all_nan(const Eigen::MatrixXd& m) { return m.array().isNaN().all(); }

/// The end of the valid interval along the meridian at azimuth phi: the
/// largest theta in [0, pi] that projects validly, found by a scan and then
/// bisection to double precision. Assumes theta = 0 projects.
template <typename Model>
double boundary_angle(const Model& cam, double phi) {
  constexpr int kScan = 1440;  // 0.125 deg
  double lo = 0;
  for (int i = 1; i <= kScan; ++i) {
    const double theta = kPi * i / kScan;
    if (!cam.valid(meridian_point(theta, phi))) {
      double hi = theta;
      while (hi - lo > 4 * kEps) {
        const double mid = 0.5 * (lo + hi);
        (cam.valid(meridian_point(mid, phi)) ? lo : hi) = mid;
      }
      return lo;
    }
    lo = theta;
  }
  return kPi;
}

/// How many pixels the image moves per radian of ray rotation, in the
/// direction where it moves least: the smaller singular value of d_uv_d_X
/// restricted to the plane orthogonal to the unit direction d. It goes to 0
/// at a fold, where the unprojection is ill-conditioned.
template <typename Model>
double pixels_per_radian(const Model& cam, const Vec3d& d) {
  Vec2d uv;
  conica::Mat23<double> d_uv_d_X;
  if (!cam.project(d, uv, &d_uv_d_X)) return kNaN;
  const Vec3d t1 = d.unitOrthogonal(), t2 = d.cross(t1);
  Eigen::Matrix<double, 3, 2> tangent;
  tangent << t1, t2;
  const Eigen::Matrix2d J = d_uv_d_X * tangent;
  return Eigen::JacobiSVD<Eigen::Matrix2d>(J).singularValues()[1];
}

// Round-trip tolerances.
//
// The iterative unprojections (ucmd, kb4, pinhole) stop at a residual of
// conica::detail::kUnprojectTolerancePx = 1e-10 px; ten times that leaves
// room for the rounding of the closed forms and of K.
inline constexpr double kPixelTolerance = 1e-9;
// A pixel far from the principal point (a pinhole ray near 90 deg lands at
// |m| ~ 1e4) carries rounding proportional to its distance; 64 ulp of it.
inline constexpr double kPixelRelativeTolerance = 64 * kEps;
// Unit rays are computed with a few dozen flops of rounding each (~1e-15 rad).
inline constexpr double kAngleFloor = 1e-12;
inline constexpr double kUnitNormTolerance = 1e-14;

/// The pixel error a round trip may leave at pixel uv of camera `cam`.
template <typename Model>
double pixel_tolerance(const Model& cam, const Vec2d& uv) {
  const Vec2d c(cam.params()[2], cam.params()[3]);
  return kPixelTolerance + kPixelRelativeTolerance * (uv - c).norm();
}

/// The angular error a round trip may leave at unit direction d: the pixel
/// tolerance turned into an angle by the local conditioning (a pixel error e
/// moves the unprojected ray by at most e / pixels_per_radian), so the bound
/// widens near a fold instead of being one loose number everywhere.
template <typename Model>
double angle_tolerance(const Model& cam, const Vec3d& d, const Vec2d& uv) {
  return kAngleFloor + pixel_tolerance(cam, uv) / pixels_per_radian(cam, d);
}

}  // namespace conica_test
