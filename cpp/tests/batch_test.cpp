// The batch API (conica/batch.hpp) against the scalar model, for every
// registered model and every instruction set this CPU has (issue 16): the
// valid flags equal, the pixels and rays bit for bit (NaN where invalid, as
// the scalar model writes them), on random points and pixels and on the edge
// cases (NaN, +-inf, the origin, the optical axis, points behind, overflow,
// the fold, the unprojection's boundary radius, rays within a few ulps of
// the angle where a projection stops being valid, and EUCMT's D = 0 edge,
// the ulp neighbours either side of it), at lengths that are
// not multiples of any lane count, and on a batch large enough to be split
// across threads. The expected values are the scalar model's own project and
// unproject, row by row: the kernels must reproduce exactly those, but for
// the pixels and rays of the kernels with a vector atan2, sin or cos (KB4 and
// FOV both ways), which must lie within batch_detail::kProjectTolerance and
// kUnprojectTolerance of them (their valid flags are still exact); UCM-D's
// and pinhole's iterative unprojections are bit for bit. The iterative
// unprojections (KB4, UCM-D, pinhole) are also tried at their rims, where
// their solves take the most steps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace conica_test {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kRandomRows = 1003;
constexpr std::size_t kThreadedRows = 70001;  // past 2 x kRowsPerThreadMin: split on two or more cores

/// Both NaN, or the same bits (so +0 and -0 differ).
bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || std::memcmp(&a, &b, sizeof a) == 0; }

/// Restores the instruction set in use when it goes out of scope.
struct IsaGuard {
  conica::BatchIsa saved = conica::batch_isa();
  ~IsaGuard() { conica::set_batch_isa(saved); }
};

/// The normalised radii^2 where a model's unprojection ends or changes its
/// path (EUCM alpha > 0.5: eq. 39; DS alpha > 0.5; UCM xi > 1; KB4: the rim
/// theta_d_max, where its Newton solve needs the most steps, and the switch
/// to the near-axis series at kSmallAngle).
template <typename Model>
std::vector<double> boundary_radii2(const Model& cam) {
  const auto& p = cam.params();
  if constexpr (std::is_same_v<Model, conica::EUCM<double>>) {
    if (p[4] > 0.5) return {1 / ((2 * p[4] - 1) * p[5])};
  } else if constexpr (std::is_same_v<Model, conica::DoubleSphere<double>>) {
    if (p[5] > 0.5) return {1 / (2 * p[5] - 1)};
  } else if constexpr (std::is_same_v<Model, conica::UCM<double>>) {
    if (p[4] > 1) return {1 / (p[4] * p[4] - 1)};
  } else if constexpr (std::is_same_v<Model, conica::KannalaBrandt4<double>>) {
    return {cam.theta_d_max() * cam.theta_d_max(), conica::detail::kSmallAngle * conica::detail::kSmallAngle};
  }
  return {};
}

/// For the models that distort the normalised plane (pinhole, UCM-D; EUCMT's
/// tilt map), the radii^2 there, before distortion, where unprojection ends:
/// the fold, where the Newton solve from the series gives up and the robust
/// path takes over (without a fold, the far field r = 10 and 1000, where the
/// series diverges and the robust path's radial solve takes log-space
/// steps), UCM-D's xi > 1 limit of the lift, and EUCMT's EUCM fold (alpha >
/// 0.5: eq. 39).
template <typename Model>
std::vector<double> undistorted_boundary_radii2(const Model& cam) {
  std::vector<double> radii2;
  if constexpr (std::is_same_v<Model, conica::EUCMT<double>>) {
    const auto& p = cam.params();
    if (p[4] > 0.5) radii2.push_back(1 / ((2 * p[4] - 1) * p[5]));
  }
  if constexpr (std::is_same_v<Model, conica::Pinhole<double>> || std::is_same_v<Model, conica::UCMD<double>>) {
    radii2 = std::isfinite(cam.fold_r2()) ? std::vector<double>{cam.fold_r2()} : std::vector<double>{1e2, 1e6};
  }
  if constexpr (std::is_same_v<Model, conica::UCMD<double>>) {
    const double xi = cam.params()[4];
    if (xi > 1) radii2.push_back(1 / (xi * xi - 1));
  }
  return radii2;
}

/// The normalised pixel (before K) of m = (x, y): the distortion of the
/// models that have one, EUCMT's tilt map (eucmt.hpp's header: ((x - t1 t2 y)
/// / D, y / D), D = 1 + t2 x - t1 y), else m.
template <typename Model>
Vec2d distorted(const Model& cam, double x, double y) {
  if constexpr (std::is_same_v<Model, conica::Pinhole<double>> || std::is_same_v<Model, conica::UCMD<double>>) {
    return cam.distortion().distort(Vec2d(x, y));
  } else if constexpr (std::is_same_v<Model, conica::EUCMT<double>>) {
    const double t1 = cam.params()[6], t2 = cam.params()[7], D = 1 + t2 * x - t1 * y;
    return {(x - t1 * t2 * y) / D, y / D};
  }
  return {x, y};
}

/// Where f changes sign between a and b (either order) from f > 0 to f <= 0:
/// adjacent doubles lo, hi with f(lo) > 0 >= f(hi), by bisection, and the
/// doubles up to 4 ulps either side of each appended to `out`; nothing where
/// f(a), f(b) do not bracket a change (NaN included). Returns how many of the
/// appended doubles give f = 0 exactly.
template <typename F>
int add_sign_change(const F& f, double a, double b, std::vector<double>& out) {
  if (f(b) > 0) std::swap(a, b);
  if (!(f(a) > 0 && f(b) <= 0)) return 0;
  const std::size_t first = out.size();
  for (double mid = a + (b - a) / 2; mid != a && mid != b; mid = a + (b - a) / 2) (f(mid) > 0 ? a : b) = mid;
  for (double x : {a, b}) {
    out.push_back(x);
    double up = x, down = x;
    for (int k = 0; k < 4; ++k) {
      up = std::nextafter(up, kInf);
      down = std::nextafter(down, -kInf);
      out.insert(out.end(), {up, down});
    }
  }
  return static_cast<int>(std::count_if(out.begin() + first, out.end(), [&](double x) { return f(x) == 0; }));
}

// EUCMT's edge of the tilt map, D = 0, where its validity ends past EUCM's:
// the vector kernels' D > 0 and det > 0 must flip exactly where the scalar
// model's do. Each line is crossed at two places: on the u (or x) axis, and
// at its point nearest the principal point (or the optical axis); the
// samples with t2 = 0 have t1 = 0 too, and no edge.

/// Pixels on the line det(a, b) = 1 - t2 a + t1 (1 - t2^2) b = 0 of the
/// normalised pixel (a, b) = K^-1 p (eucmt.hpp's inverse, written out here),
/// crossed along u: the last pixel with det > 0, the first with det <= 0
/// (det = 0 exactly where the rounding gives it) and 4 ulps of u either side.
/// Returns how many have det = 0 exactly.
template <typename Model>
int add_tilt_edge_pixels(const Model& cam, std::vector<double>& uv) {
  int zeros = 0;
  if constexpr (std::is_same_v<Model, conica::EUCMT<double>>) {
    const auto& p = cam.params();
    const double t1 = p[6], t2 = p[7];
    if (t2 == 0) return 0;
    const double g1 = t1 * (1 - t2 * t2), gg = t2 * t2 + g1 * g1;  // det = 1 + (-t2, g1) . (a, b)
    for (const Vec2d& n : {Vec2d(1 / t2, 0), Vec2d(t2 / gg, -g1 / gg)}) {
      const double u = p[2] + p[0] * n[0], v = p[3] + p[1] * n[1], du = 1e-6 * (std::abs(u) + p[0]);
      const auto det = [&](double w) {
        return 1 - t2 * ((w - p[2]) / p[0]) + t1 * (1 - t2 * t2) * ((v - p[3]) / p[1]);
      };
      std::vector<double> us;
      zeros += add_sign_change(det, u - du, u + du, us);
      for (double w : us) uv.insert(uv.end(), {w, v});
    }
  }
  return zeros;
}

/// Points where D = 1 + t2 mx - t1 my = 0 of EUCM's m (the unit EUCM's
/// projection with the camera's alpha and beta): the rays of m on that line
/// (where EUCM lifts them), crossed along x as add_tilt_edge_pixels crosses
/// u, at depths 1 and 1e3. Returns how many have D = 0 exactly at depth 1.
template <typename Model>
int add_tilt_edge_points(const Model& cam, std::vector<double>& X) {
  int zeros = 0;
  if constexpr (std::is_same_v<Model, conica::EUCMT<double>>) {
    const auto& p = cam.params();
    const double t1 = p[6], t2 = p[7];
    if (t2 == 0) return 0;
    typename conica::EUCM<double>::Params unit;
    unit << 1, 1, 0, 0, p[4], p[5];
    const conica::EUCM<double> eucm(unit);
    const double tt = t1 * t1 + t2 * t2;  // D = 1 + (t2, -t1) . m
    for (const Vec2d& m : {Vec2d(-1 / t2, 0), Vec2d(-t2 / tt, t1 / tt)}) {
      Vec3d ray;
      if (!eucm.unproject(m, ray)) continue;
      const auto D = [&](double x) {
        Vec2d e;
        return eucm.project(Vec3d(x, ray[1], ray[2]), e) ? 1 + t2 * e[0] - t1 * e[1] : kNaN;
      };
      const double dx = 1e-6 * (std::abs(ray[0]) + 1);
      std::vector<double> xs;
      zeros += add_sign_change(D, ray[0] - dx, ray[0] + dx, xs);
      for (double depth : {1.0, 1e3}) {
        for (double x : xs) X.insert(X.end(), {depth * x, depth * ray[1], depth * ray[2]});
      }
    }
  }
  return zeros;
}

/// Pixels: the principal point, non-finite pixels, pixels at and around the
/// boundary radius, far outside the image, then random over and past it.
template <typename Model>
std::vector<double> test_pixels(const Model& cam, const Sample& s, std::mt19937_64& rng) {
  const auto& p = cam.params();
  const double u0 = p[2], v0 = p[3];
  std::vector<double> uv = {u0,   v0, kNaN,  v0,   u0,   kNaN,  kInf,  v0,     -kInf,  v0,        u0,
                            kInf, u0, -kInf, kNaN, kNaN, 1e300, 1e300, -1e300, 1e-300, u0 + 1e-9, v0};
  for (double r2 : boundary_radii2(cam)) {
    for (double scale : {1 - 1e-12, 1 - 1e-16, 1.0, 1 + 1e-16, 1 + 1e-12}) {
      const double r = std::sqrt(r2 * scale / 2);
      uv.insert(uv.end(), {u0 + p[0] * r, v0 + p[1] * r, u0 - p[0] * r * std::sqrt(2.0), v0});
    }
  }
  for (double r2 : undistorted_boundary_radii2(cam)) {
    if (!std::isfinite(r2)) continue;
    for (double scale : {1 - 1e-6, 1 - 1e-12, 1 - 1e-16, 1.0, 1 + 1e-16, 1 + 1e-12}) {
      const double r = std::sqrt(r2 * scale / 2);
      for (const Vec2d& md : {distorted(cam, r, r), distorted(cam, -r * std::sqrt(2.0), 0.0)}) {
        uv.insert(uv.end(), {u0 + p[0] * md[0], v0 + p[1] * md[1]});
      }
    }
  }
  add_tilt_edge_pixels(cam, uv);
  std::uniform_real_distribution<double> u(-s.width, 2.0 * s.width), v(-s.height, 2.0 * s.height);
  while (uv.size() < 2 * kRandomRows) uv.insert(uv.end(), {u(rng), v(rng)});
  return uv;
}

/// The angles from the optical axis where a projection's validity ends and
/// the scalar model decides it by atan2 (KB4: theta_max; FOV: pi, straight
/// back).
template <typename Model>
std::vector<double> limit_angles(const Model& cam) {
  if constexpr (std::is_same_v<Model, conica::KannalaBrandt4<double>>) return {cam.theta_max()};
  if constexpr (std::is_same_v<Model, conica::FOV<double>>) return {conica::kPi};
  return {};
}

/// `count` rays at the limit angles and up to `ulps` ulps of the angle either
/// side, at random azimuths and depths: where a vector atan2 that rounds
/// otherwise than std::atan2 would flip the valid flag.
template <typename Model>
void add_limit_rays(const Model& cam, int count, int ulps, std::mt19937_64& rng, std::vector<double>& X) {
  std::uniform_real_distribution<double> azimuth(0, 2 * conica::kPi), log_depth(-2, 2);
  for (double limit : limit_angles(cam)) {
    for (int i = 0; i < count; ++i) {
      const int shift = i % (2 * ulps + 1) - ulps;
      double theta = limit;
      for (int k = 0; k < std::abs(shift); ++k) theta = std::nextafter(theta, shift * 10.0);
      const double phi = azimuth(rng), depth = std::pow(10.0, log_depth(rng));
      X.insert(X.end(), {depth * std::sin(theta) * std::cos(phi), depth * std::sin(theta) * std::sin(phi),
                         depth * std::cos(theta)});
    }
  }
}

/// Points: the origin, the optical axis both ways, points behind and to the
/// side, non-finite and overflowing points, the rays of the boundary pixels
/// (the fold) and points just either side of them, then random directions
/// over the whole sphere at random depths.
template <typename Model>
std::vector<double> test_points(const Model& cam, const std::vector<double>& pixels, std::mt19937_64& rng) {
  std::vector<double> X = {0, 0, 0,     0,     0,     1,     0,      0, -1,     0,    0,    1e-300, 1,     0,
                           0, 0, -1,    0,     1,     1,     -1,     0, 0,      kInf, 0,    0,      -kInf, kInf,
                           0, 1, -kInf, 0,     1,     0,     kInf,   1, kNaN,   0,    1,    0,      kNaN,  1,
                           0, 0, kNaN,  1e300, 1e300, 1e300, 1e-310, 0, 1e-310, kInf, kInf, kInf};
  for (std::size_t i = 0; i < 2 * 24; i += 2) {  // the rays of the first pixels: boundary and edge cases
    Vec3d ray;
    cam.unproject(Vec2d(pixels[i], pixels[i + 1]), ray);
    for (double dz : {-1e-12, 0.0, 1e-12}) X.insert(X.end(), {ray[0], ray[1], ray[2] + dz});
  }
  add_limit_rays(cam, 24, 1, rng, X);  // at the limit and one ulp either side
  add_tilt_edge_points(cam, X);
  std::uniform_real_distribution<double> log_depth(-3, 3);
  while (X.size() < 3 * kRandomRows) {
    const Vec3d d = random_direction(rng) * std::pow(10.0, log_depth(rng));
    X.insert(X.end(), {d[0], d[1], d[2]});
  }
  return X;
}

/// Both NaN, or within tol (scale + |expected|) of each other (the same bits where tol is 0).
bool close(double actual, double expected, double tol, double scale) {
  if (tol == 0) return same(actual, expected);
  return (std::isnan(actual) && std::isnan(expected)) ||
         std::abs(actual - expected) <= tol * (scale + std::abs(expected));
}

/// The batch call's outputs equal the scalar model's, row by row, on the first
/// n rows: the valid flags exactly, the pixels within the model's
/// kProjectTolerance (0: bit for bit).
template <typename Model>
void expect_project_matches(const Model& cam, const std::vector<double>& X, std::size_t n, const std::string& what) {
  const double tol = conica::batch_detail::kProjectTolerance<Model>, f = std::max(cam.params()[0], cam.params()[1]);
  std::vector<double> uv(2 * n, -1.0);
  std::unique_ptr<bool[]> valid(new bool[n + 1]);
  conica::project_batch(cam, X.data(), n, uv.data(), valid.get());
  for (std::size_t i = 0; i < n; ++i) {
    Vec2d q;
    const bool ok = cam.project(Vec3d(X[3 * i], X[3 * i + 1], X[3 * i + 2]), q);
    ASSERT_EQ(valid[i], ok) << what << " row " << i << " X=" << X[3 * i] << "," << X[3 * i + 1] << "," << X[3 * i + 2];
    ASSERT_TRUE(close(uv[2 * i], q[0], tol, f) && close(uv[2 * i + 1], q[1], tol, f))
        << what << " row " << i << " batch " << uv[2 * i] << "," << uv[2 * i + 1] << " scalar " << str(q);
    if (!ok) {
      ASSERT_TRUE(std::isnan(uv[2 * i]) && std::isnan(uv[2 * i + 1])) << what << " row " << i;
    }
  }
}

/// As expect_project_matches, the rays within the model's kUnprojectTolerance.
template <typename Model>
void expect_unproject_matches(const Model& cam, const std::vector<double>& uv, std::size_t n, const std::string& what) {
  const double tol = conica::batch_detail::kUnprojectTolerance<Model>;
  std::vector<double> rays(3 * n, -1.0);
  std::unique_ptr<bool[]> valid(new bool[n + 1]);
  conica::unproject_batch(cam, uv.data(), n, rays.data(), valid.get());
  for (std::size_t i = 0; i < n; ++i) {
    Vec3d r;
    const bool ok = cam.unproject(Vec2d(uv[2 * i], uv[2 * i + 1]), r);
    ASSERT_EQ(valid[i], ok) << what << " row " << i << " uv=" << uv[2 * i] << "," << uv[2 * i + 1];
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(close(rays[3 * i + k], r[k], tol, 0.0))
          << what << " row " << i << " coordinate " << k << " batch " << rays[3 * i + k] << " scalar " << r[k];
    }
    if (!ok) {
      ASSERT_TRUE(std::isnan(rays[3 * i]) && std::isnan(rays[3 * i + 2])) << what << " row " << i;
    }
  }
}

template <typename Model>
class BatchApi : public ::testing::Test {};
TYPED_TEST_SUITE(BatchApi, ModelTypes, ModelName);

TYPED_TEST(BatchApi, EveryInstructionSetGivesTheScalarModel) {
  using Model = TypeParam;
  const IsaGuard guard;
  for (conica::BatchIsa isa : conica::available_batch_isas()) {
    conica::set_batch_isa(isa);
    for (const Sample& s : SamplesOf<Model>::get()) {
      const Model cam = make_model<Model>(s);
      std::mt19937_64 rng(kSeed);
      const std::vector<double> uv = test_pixels(cam, s, rng);
      const std::vector<double> X = test_points(cam, uv, rng);
      const std::string what = std::string(conica::to_string(isa)) + " " + s.name;
      for (std::size_t n :
           {std::size_t(0), std::size_t(1), std::size_t(7), std::size_t(9), std::size_t(17), kRandomRows}) {
        expect_project_matches(cam, X, n, what + " n=" + std::to_string(n));
        expect_unproject_matches(cam, uv, n, what + " n=" + std::to_string(n));
      }
      // Shifted by one row, so that every edge case falls in another lane.
      const std::vector<double> X1(X.begin() + 3, X.end()), uv1(uv.begin() + 2, uv.end());
      expect_project_matches(cam, X1, kRandomRows - 1, what + " shifted");
      expect_unproject_matches(cam, uv1, kRandomRows - 1, what + " shifted");
    }
  }
}

TYPED_TEST(BatchApi, ALargeBatchSplitAcrossThreadsGivesTheScalarModel) {
  using Model = TypeParam;
  const IsaGuard guard;
  const Sample s = SamplesOf<Model>::get().front();
  const Model cam = make_model<Model>(s);
  std::mt19937_64 rng(kSeed);
  std::vector<double> uv = test_pixels(cam, s, rng), X = test_points(cam, uv, rng);
  std::uniform_real_distribution<double> u(0, s.width), v(0, s.height);  // in the image: the iterative ones stay quick
  while (uv.size() < 2 * kThreadedRows) uv.insert(uv.end(), {u(rng), v(rng)});
  while (X.size() < 3 * kThreadedRows) {
    const Vec3d d = random_direction(rng);
    X.insert(X.end(), {d[0], d[1], d[2]});
  }
  for (conica::BatchIsa isa : conica::available_batch_isas()) {
    conica::set_batch_isa(isa);
    expect_project_matches(cam, X, kThreadedRows, conica::to_string(isa));
    expect_unproject_matches(cam, uv, kThreadedRows, conica::to_string(isa));
  }
}

/// 4000 rays within 4 ulps of a limit angle, at the lengths the first test uses, under every ISA.
template <typename Model>
void expect_limit_rays_match(const Model& cam, const std::string& name) {
  const IsaGuard guard;
  std::mt19937_64 rng(kSeed);
  std::vector<double> X;
  add_limit_rays(cam, 4000, 4, rng, X);
  for (conica::BatchIsa isa : conica::available_batch_isas()) {
    conica::set_batch_isa(isa);
    for (std::size_t n :
         {std::size_t(0), std::size_t(1), std::size_t(7), std::size_t(9), std::size_t(17), X.size() / 3}) {
      expect_project_matches(cam, X, n, std::string(conica::to_string(isa)) + " " + name + " n=" + std::to_string(n));
    }
  }
}

// KB4 with k1 = -0.25 alone folds at theta^2 = 1 / (3 * 0.25) (theta_max
// 1.1547): found by a search (one-off, not in the suite) to be an angle where
// the vector atan2 rounds otherwise than std::atan2 on one ray in ten within
// 3 ulps of it, so that without the scalar fix-up of the lanes near theta_max some
// valid flags here differ from the scalar model's (checked: they do).
TEST(BatchLimitAngle, Kb4RaysAtAFoldWhereTheVectorAtan2RoundsOtherwiseKeepTheScalarFlags) {
  conica::KannalaBrandt4<double>::Params p;
  p << 300, 300, 320, 240, -0.25, 0, 0, 0;
  const conica::KannalaBrandt4<double> cam(p);
  ASSERT_NEAR(cam.theta_max(), 1 / std::sqrt(0.75), 1e-9);
  expect_limit_rays_match(cam, "kb4 k1=-0.25");
}

// FOV's one limit is a < pi (straight back): rays within 4 ulps of it on
// two of the test cameras. Near pi the vector atan2 rounds as std::atan2 on
// every ray tried (2e5 per camera, one-off search), so this passes with or
// without the fix-up; it checks the flags and NaN pixels there.
TEST(BatchLimitAngle, FovRaysNextToStraightBackKeepTheScalarFlags) {
  for (double w : {0.1, 2.5}) {
    conica::FOV<double>::Params p;
    p << 500, 500, 320, 240, w;
    expect_limit_rays_match(conica::FOV<double>(p), "fov w=" + std::to_string(w));
  }
}

/// `count` pixels at random azimuths whose radius (normalised, before the
/// distortion of the models that have one) lies within up to 1e-3 relative
/// of each of the model's boundary radii (log-uniform offsets from 1e-16):
/// where the iterative unprojections need the most steps, bisect, take their
/// log-space steps or fall back to their robust path.
template <typename Model>
std::vector<double> rim_pixels(const Model& cam, int count, std::mt19937_64& rng) {
  const auto& p = cam.params();
  std::uniform_real_distribution<double> azimuth(0, 2 * conica::kPi), log_offset(-16, -3);
  std::vector<double> radii2 = boundary_radii2(cam), undistorted = undistorted_boundary_radii2(cam), uv;
  for (const bool distort : {false, true}) {
    for (double r2 : distort ? undistorted : radii2) {
      if (!std::isfinite(r2)) continue;
      for (int i = 0; i < count; ++i) {
        const double r = std::sqrt(r2) * (1 + (i % 2 ? 1 : -1) * std::pow(10.0, log_offset(rng))), a = azimuth(rng);
        const Vec2d md =
            distort ? distorted(cam, r * std::cos(a), r * std::sin(a)) : Vec2d(r * std::cos(a), r * std::sin(a));
        uv.insert(uv.end(), {p[2] + p[0] * md[0], p[3] + p[1] * md[1]});
      }
    }
  }
  return uv;
}

/// rim_pixels unprojected under every ISA at the lengths the first test uses.
template <typename Model>
void expect_rim_pixels_match(const Model& cam, const std::string& name) {
  const IsaGuard guard;
  std::mt19937_64 rng(kSeed);
  const std::vector<double> uv = rim_pixels(cam, 2000, rng);
  ASSERT_GT(uv.size(), 0u) << name;
  for (conica::BatchIsa isa : conica::available_batch_isas()) {
    conica::set_batch_isa(isa);
    for (std::size_t n :
         {std::size_t(0), std::size_t(1), std::size_t(7), std::size_t(9), std::size_t(17), uv.size() / 2}) {
      expect_unproject_matches(cam, uv, n,
                               std::string(conica::to_string(isa)) + " " + name + " n=" + std::to_string(n));
    }
  }
}

// The iterative unprojections (KB4, UCM-D, pinhole) at their rims, on every
// test camera and on a KB4 lens that folds (k1 = -0.25: theta_max 1.1547),
// where the solve's last steps bracket a root of vanishing slope.
TYPED_TEST(BatchApi, PixelsAtTheRimWhereNewtonNeedsTheMostStepsGiveTheScalarModel) {
  using Model = TypeParam;
  if constexpr (std::is_same_v<Model, conica::KannalaBrandt4<double>> || std::is_same_v<Model, conica::UCMD<double>> ||
                std::is_same_v<Model, conica::Pinhole<double>>) {
    for (const Sample& s : SamplesOf<Model>::get()) expect_rim_pixels_match(make_model<Model>(s), s.name);
    if constexpr (std::is_same_v<Model, conica::KannalaBrandt4<double>>) {
      conica::KannalaBrandt4<double>::Params p;
      p << 300, 300, 320, 240, -0.25, 0, 0, 0;
      expect_rim_pixels_match(conica::KannalaBrandt4<double>(p), "kb4 k1=-0.25");
    }
  } else {
    GTEST_SKIP() << "closed-form unprojection: no iterations";
  }
}

// EUCMT's D = 0 edge alone (add_tilt_edge_pixels, add_tilt_edge_points; the
// first test mixes the same rows among its random ones), under every ISA at
// every length, with a check that the rows do cross the edge: on the
// samples where D = 0 lies inside EUCM's valid field, both valid and invalid
// flags among them, and det = 0 and D = 0 exactly on some (the scalar
// model's boundary case itself; measured: on every tilted sample's pixels,
// and on the points of the two samples whose EUCM field reaches D = 0).
TEST(BatchTiltEdge, EucmtRowsEitherSideOfDZeroKeepTheScalarFlags) {
  using Model = conica::EUCMT<double>;
  const IsaGuard guard;
  int crossed_pixels = 0, crossed_points = 0, zero_det = 0, zero_D = 0;
  for (const Sample& s : SamplesOf<Model>::get()) {
    const Model cam = make_model<Model>(s);
    std::vector<double> uv, X;
    zero_det += add_tilt_edge_pixels(cam, uv);
    zero_D += add_tilt_edge_points(cam, X);
    std::vector<int> pixel_flags, point_flags;
    for (std::size_t i = 0; i < uv.size(); i += 2) {
      Vec3d r;
      pixel_flags.push_back(cam.unproject(Vec2d(uv[i], uv[i + 1]), r));
    }
    for (std::size_t i = 0; i < X.size(); i += 3) {
      Vec2d q;
      point_flags.push_back(cam.project(Vec3d(X[i], X[i + 1], X[i + 2]), q));
    }
    const auto both = [](const std::vector<int>& f) {
      return std::count(f.begin(), f.end(), 1) > 0 && std::count(f.begin(), f.end(), 0) > 0;
    };
    crossed_pixels += both(pixel_flags);
    crossed_points += both(point_flags);
    for (conica::BatchIsa isa : conica::available_batch_isas()) {
      conica::set_batch_isa(isa);
      const std::string what = std::string(conica::to_string(isa)) + " " + s.name;
      for (std::size_t n : {std::size_t(0), std::size_t(1), std::size_t(7), std::size_t(9), std::size_t(17)}) {
        expect_project_matches(cam, X, std::min(n, X.size() / 3), what + " n=" + std::to_string(n));
        expect_unproject_matches(cam, uv, std::min(n, uv.size() / 2), what + " n=" + std::to_string(n));
      }
      expect_project_matches(cam, X, X.size() / 3, what + " all edge points");
      expect_unproject_matches(cam, uv, uv.size() / 2, what + " all edge pixels");
    }
  }
  EXPECT_GT(crossed_pixels, 0);
  EXPECT_GT(crossed_points, 0);
  EXPECT_GT(zero_det, 0);
  EXPECT_GT(zero_D, 0);
}

TEST(BatchAnyCamera, VisitsTheModelItHolds) {
  const conica::AnyCamera<double> any = conica::make_camera("ucm", {300, 300, 320, 240, 0.9});
  const conica::UCM<double>& ucm = std::get<conica::UCM<double>>(any);
  const std::vector<double> X = {0.1, -0.2, 1.0, 0, 0, -1, 3, 0, 0.5};
  std::vector<double> uv(6);
  bool valid[3];
  conica::project_batch(any, X.data(), 3, uv.data(), valid);
  for (int i = 0; i < 3; ++i) {
    Vec2d q;
    EXPECT_EQ(valid[i], ucm.project(Vec3d(X[3 * i], X[3 * i + 1], X[3 * i + 2]), q));
    EXPECT_TRUE(same(uv[2 * i], q[0]) && same(uv[2 * i + 1], q[1])) << i;
  }
  std::vector<double> rays(9);
  conica::unproject_batch(any, uv.data(), 3, rays.data(), valid);
  EXPECT_TRUE(valid[0] && !valid[1] && valid[2]);
}

TEST(BatchIsaSwitch, NamesRoundTripAndUnknownNamesAreRejected) {
  for (conica::BatchIsa isa :
       {conica::BatchIsa::scalar, conica::BatchIsa::avx2, conica::BatchIsa::avx512, conica::BatchIsa::neon}) {
    EXPECT_EQ(conica::batch_isa_from_string(conica::to_string(isa)), isa);
  }
  EXPECT_THROW(conica::batch_isa_from_string("sse9"), std::invalid_argument);
  EXPECT_EQ(conica::available_batch_isas().front(), conica::BatchIsa::scalar);
}

TEST(BatchIsaSwitch, AnUnavailableIsaIsRefusedAndTheCurrentOneKept) {
  const IsaGuard guard;
  const conica::BatchIsa before = conica::batch_isa();
#if defined(CONICA_BATCH_X86)
  EXPECT_THROW(conica::set_batch_isa(conica::BatchIsa::neon), std::invalid_argument);
#else
  EXPECT_THROW(conica::set_batch_isa(conica::BatchIsa::avx512), std::invalid_argument);
#endif
  EXPECT_EQ(conica::batch_isa(), before);
}

TEST(BatchIsaSwitch, TheEnvironmentVariableCapsTheDefault) {
  const char* saved = std::getenv("CONICA_SIMD");
  const std::string restore = saved ? saved : "";
  setenv("CONICA_SIMD", "scalar", 1);
  EXPECT_EQ(conica::batch_detail::default_batch_isa(), conica::BatchIsa::scalar);
#if defined(CONICA_BATCH_X86)
  if (conica::batch_isa_available(conica::BatchIsa::avx2)) {
    setenv("CONICA_SIMD", "avx2", 1);
    EXPECT_EQ(conica::batch_detail::default_batch_isa(), conica::BatchIsa::avx2);
  }
  setenv("CONICA_SIMD", "avx512", 1);
  EXPECT_EQ(conica::batch_detail::default_batch_isa(), conica::available_batch_isas().back());
#endif
  setenv("CONICA_SIMD", "fast", 1);
  EXPECT_THROW(conica::batch_detail::default_batch_isa(), std::invalid_argument);
  if (saved) {
    setenv("CONICA_SIMD", restore.c_str(), 1);
  } else {
    unsetenv("CONICA_SIMD");
  }
}

}  // namespace
}  // namespace conica_test
