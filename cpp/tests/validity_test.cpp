// "Invalid" means geometry (issue 2, ARCHITECTURE.md): along every meridian
// the valid rays form one interval starting at the optical axis, the image
// radius grows strictly over it (no fold inside the valid region), and every
// ray beyond it is flagged with a NaN pixel. For EUCM the flag is also checked
// against the paper's condition written out here independently.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "eucm_paper.hpp"
#include "test_support.hpp"

namespace conica_test {
namespace {

constexpr int kMeridians = 12;
constexpr int kThetaSteps = 1440;  // 0.125 deg from 0 to pi
// Just inside the boundary the radius is compared at this spacing: fine
// enough to catch a valid region that runs a little past a fold, where the
// radius turns back by ~ (step)^2 / 2 (relative), still far above rounding.
constexpr double kFineStep = 1e-5;
constexpr int kFineSteps = 200;

/// The radius on the normalised plane, |((u - u0) / fu, (v - v0) / fv)|.
template <typename Model>
double normalized_radius(const Model& cam, const Vec2d& uv) {
  const auto& p = cam.params();
  return std::hypot((uv[0] - p[2]) / p[0], (uv[1] - p[3]) / p[1]);
}

inline double meridian_phi(int k) { return 2 * kPi * (k + 0.25) / kMeridians; }

template <typename Model>
class Validity : public ::testing::Test {};
TYPED_TEST_SUITE(Validity, ModelTypes, ModelName);

TYPED_TEST(Validity, MeridiansAreValidOnOneIntervalFromTheAxis) {
  using Model = TypeParam;
  for (const Sample& s : SamplesOf<Model>::get()) {
    const Model cam = make_model<Model>(s);
    Failures failures;
    for (int k = 0; k < kMeridians; ++k) {
      const double phi = meridian_phi(k);
      bool inside = true;
      double previous_radius = -1;
      for (int i = 0; i <= kThetaSteps; ++i) {
        const double theta = kPi * i / kThetaSteps;
        const Vec3d X = meridian_point(theta, phi);
        Vec2d uv;
        const bool valid = cam.project(X, uv);
        if (valid != cam.valid(X)) failures.add("project and valid() disagree at theta=", theta, " phi=", phi);
        if (i == 0 && !valid) failures.add("the optical axis is invalid");
        if (!valid) {
          inside = false;
          if (!all_nan(uv)) failures.add("invalid theta=", theta, " phi=", phi, " gives uv=", str(uv));
          continue;
        }
        if (!inside) failures.add("theta=", theta, " phi=", phi, " is valid after an invalid stretch");
        const double radius = normalized_radius(cam, uv);
        if (!(radius > previous_radius)) {
          failures.add("radius does not increase at theta=", theta, " phi=", phi, ": ", previous_radius, " -> ",
                       radius);
        }
        previous_radius = radius;
      }
    }
    EXPECT_EQ(failures.count, 0) << s.name << ": " << failures;
  }
}

TYPED_TEST(Validity, RadiusStillIncreasesJustInsideTheBoundary) {
  using Model = TypeParam;
  for (const Sample& s : SamplesOf<Model>::get()) {
    const Model cam = make_model<Model>(s);
    Failures failures;
    for (int k = 0; k < kMeridians; ++k) {
      const double phi = meridian_phi(k), boundary = boundary_angle(cam, phi);
      double previous_radius = -1;
      for (int i = kFineSteps; i >= 0; --i) {
        const double theta = boundary - i * kFineStep;
        Vec2d uv;
        if (!cam.project(meridian_point(theta, phi), uv)) {
          failures.add("theta=", theta, " inside the boundary ", boundary, " is invalid");
          break;
        }
        const double radius = normalized_radius(cam, uv);
        if (!(radius > previous_radius)) {
          failures.add("radius turns back at theta=", theta, " (boundary ", boundary, ", phi=", phi,
                       "): ", previous_radius, " -> ", radius);
          break;
        }
        previous_radius = radius;
      }
      Vec2d uv;
      const double beyond = boundary + kFineStep;
      if (beyond <= kPi && cam.project(meridian_point(beyond, phi), uv)) {
        failures.add("theta=", beyond, " beyond the boundary ", boundary, " projects");
      }
    }
    EXPECT_EQ(failures.count, 0) << s.name << ": " << failures;
  }
}

TYPED_TEST(Validity, ProjectionDependsOnlyOnTheDirection) {
  using Model = TypeParam;
  constexpr double kScaleTolerance = 1e-12;  // relative: X and lambda X differ only by rounding
  std::mt19937_64 rng(kSeed + 3);
  std::uniform_real_distribution<double> log_scale(-3, 3);
  for (const Sample& s : SamplesOf<Model>::get()) {
    const Model cam = make_model<Model>(s);
    Failures failures;
    for (const Vec3d& d : sphere_directions(2000)) {
      const double lambda = std::pow(10.0, log_scale(rng));
      Vec2d uv, uv_scaled;
      const bool valid = cam.project(d, uv), valid_scaled = cam.project(lambda * d, uv_scaled);
      if (valid != valid_scaled) {
        failures.add("X=", str(d), " and ", lambda, " X differ in validity");
      } else if (valid && !((uv - uv_scaled).norm() <= kScaleTolerance * (1 + uv.norm()))) {
        failures.add("X=", str(d), " uv=", str(uv), " but ", lambda, " X gives ", str(uv_scaled));
      }
    }
    EXPECT_EQ(failures.count, 0) << s.name << ": " << failures;
  }
}

// --- EUCM against the paper, written out independently of eucm.hpp ---------

using EUCMd = conica::EUCM<double>;

TEST(EucmValidity, FlagMatchesThePaperConditionOverTheSphere) {
  std::mt19937_64 rng(kSeed + 4);
  std::uniform_real_distribution<double> depth(0.01, 100);
  for (const Sample& s : SamplesOf<EUCMd>::get()) {
    const EUCMd cam = make_model<EUCMd>(s);
    Failures failures;
    for (const Vec3d& d : sphere_directions(20000)) {
      const Vec3d X = depth(rng) * d;
      if (cam.valid(X) != paper_valid(eucm_shape_of(s), X)) failures.add("X=", str(X));
    }
    EXPECT_EQ(failures.count, 0) << s.name << ": " << failures;
  }
}

TEST(EucmValidity, FlagSwitchesAtThePaperBoundaryAngle) {
  for (const Sample& s : SamplesOf<EUCMd>::get()) {
    const EUCMd cam = make_model<EUCMd>(s);
    const double boundary = paper_boundary_angle(eucm_shape_of(s));
    for (int k = 0; k < kMeridians; ++k) {
      const double phi = meridian_phi(k);
      const Vec3d inside = meridian_point(boundary - kBoundarySide, phi);
      EXPECT_TRUE(cam.valid(inside)) << s.name << " theta=" << boundary - kBoundarySide;
      EXPECT_TRUE(paper_valid(eucm_shape_of(s), inside)) << s.name;
      if (boundary + kBoundarySide <= kPi) {
        const Vec3d outside = meridian_point(boundary + kBoundarySide, phi);
        EXPECT_FALSE(cam.valid(outside)) << s.name << " theta=" << boundary + kBoundarySide;
        EXPECT_FALSE(paper_valid(eucm_shape_of(s), outside)) << s.name;
      }
    }
  }
}

// alpha 0.75, beta 0.5: the widest point of the ellipse is (r, z) = (2, -0.5)
// (eq. 39: r^2 = 1 / (0.5 * 0.5) = 4; z = -0.25 / 0.5), where
// rho = sqrt(0.5 * 4 + 0.25) = 1.5 and eta = 0.75 * 1.5 - 0.25 * 0.5 = 1, all
// exact in binary, so the closed boundary can be tested exactly.
class EucmWidestPoint : public ::testing::Test {
 protected:
  static EUCMd camera() {
    EUCMd::Params p;
    p << 200.0, 200.0, 320.0, 240.0, 0.75, 0.5;
    return EUCMd(p);
  }
  static constexpr double kR = 2, kZ = -0.5;
};

TEST_F(EucmWidestPoint, TheWidestPointIsValidAndProjectsToTheUnprojectionLimit) {
  const EUCMd cam = camera();
  for (const Vec3d& X : {Vec3d(kR, 0, kZ), Vec3d(0, -kR, kZ), Vec3d(-kR, 0, kZ)}) {
    EXPECT_EQ(cam.eta(X), 1.0) << str(X);  // on the projection surface (eq. 17)
    EXPECT_TRUE(paper_valid({0.75, 0.5}, X));
    for (double scale : {1.0, 3.0}) {
      Vec2d uv;
      ASSERT_TRUE(cam.project(scale * X, uv)) << str(Vec3d(scale * X));
      // m = X / eta(X) = (x, y): the circle r = 2 of the normalised plane.
      EXPECT_NEAR(std::hypot(uv[0] - 320, uv[1] - 240), 200 * kR, 1e-12) << str(Vec3d(scale * X));
    }
  }
}

TEST_F(EucmWidestPoint, JustPastTheWidestPointIsInvalid) {
  const EUCMd cam = camera();
  constexpr double kDz = 1e-9;
  EXPECT_TRUE(cam.valid(Vec3d(kR, 0, kZ + kDz)));
  EXPECT_FALSE(cam.valid(Vec3d(kR, 0, kZ - kDz)));
  EXPECT_FALSE(paper_valid({0.75, 0.5}, Vec3d(kR, 0, kZ - kDz)));
}

TEST_F(EucmWidestPoint, UnprojectionEndsAtRadiusSquaredOneOverTwoAlphaMinusOneBeta) {
  const EUCMd cam = camera();
  Vec3d ray;
  // Exactly on r^2 = 1 / ((2 alpha - 1) beta) (eq. 39): eq. 37 gives z = -0.125 / 0.25 = -0.5.
  ASSERT_TRUE(cam.unproject(Vec2d(320 + 200 * kR, 240), ray));
  EXPECT_NEAR(angle_between(ray, Vec3d(kR, 0, kZ).normalized()), 0, 1e-15);
  constexpr double kDr = 1e-9;  // relative, either side of the limit
  for (double phi : {0.0, 1.0, 2.5, 4.0}) {
    const Vec2d dir(std::cos(phi), std::sin(phi));
    EXPECT_TRUE(cam.unproject(Vec2d(320, 240) + 200 * kR * (1 - kDr) * dir, ray)) << phi;
    EXPECT_FALSE(cam.unproject(Vec2d(320, 240) + 200 * kR * (1 + kDr) * dir, ray)) << phi;
    EXPECT_TRUE(all_nan(ray));
  }
}

TEST(EucmValidity, UnprojectionLimitOfEverySample) {
  constexpr double kDr = 1e-9;
  for (const Sample& s : SamplesOf<EUCMd>::get()) {
    const EUCMd cam = make_model<EUCMd>(s);
    const EucmShape e = eucm_shape_of(s);
    const double fu = s.params[0], fv = s.params[1], u0 = s.params[2], v0 = s.params[3];
    Vec3d ray;
    if (e.alpha <= 0.5) {  // eq. 38 always holds: every pixel unprojects
      EXPECT_TRUE(cam.unproject(Vec2d(u0 + 1e6 * fu, v0 - 1e6 * fv), ray)) << s.name;
      continue;
    }
    const double r_max = paper_max_unproject_radius(e);
    for (double phi : {0.3, 2.0, 3.7, 5.1}) {
      const Vec2d m(std::cos(phi), std::sin(phi));
      const Vec2d in(u0 + fu * r_max * (1 - kDr) * m[0], v0 + fv * r_max * (1 - kDr) * m[1]);
      const Vec2d out(u0 + fu * r_max * (1 + kDr) * m[0], v0 + fv * r_max * (1 + kDr) * m[1]);
      EXPECT_TRUE(cam.unproject(in, ray)) << s.name << " phi=" << phi;
      EXPECT_FALSE(cam.unproject(out, ray)) << s.name << " phi=" << phi;
    }
  }
}

}  // namespace
}  // namespace conica_test
