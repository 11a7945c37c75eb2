// The iterative unprojections (ucmd, pinhole, kb4) where their solvers change
// strategy (conica/models/detail/iterative.hpp, radial_tangential.hpp): the
// 1-D solver's plain and log-space Newton steps, every meridian swept up to
// its validity boundary (the fast 2-D Newton from the inverse series gives up
// next to the fold and far out, where the robust path takes over; a pinhole
// ray a hair from 90 deg and kb4 rays past 90 deg start far from any guess),
// and parameters as Jets, whose derivatives ride on the last Newton step.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "jacobian_points.hpp"
#include "jet_chunks.hpp"
#include "numeric_derivative.hpp"
#include "test_support.hpp"

namespace conica_test {
namespace {

using conica::detail::solve_increasing;

// --- The 1-D solver on functions whose root is known in closed form --------

/// f_and_df for solve_increasing that counts its calls.
template <typename F, typename DF>
struct Counted {
  F f;
  DF df;
  int calls = 0;
  void operator()(double x, double& value, double& derivative) {
    ++calls;
    value = f(x);
    derivative = df(x);
  }
};
template <typename F, typename DF>
Counted<F, DF> counted(F f, DF df) {
  return {f, df};
}

TEST(SolveIncreasing, PowerLawFarBelowTheGuessConvergesInFewSteps) {
  // f = x^7 from the guess x = 1e30, root 1e6 (= (1e42)^(1/7)). A plain
  // Newton step shrinks x by only 6/7 there, ~360 steps to the root; a step
  // in log space is exact for a power law.
  constexpr double kTarget = 1e42, kRoot = 1e6;
  constexpr int kFewSteps = 10;
  constexpr double kRelativeTolerance = 1e-13;  // of the target: a few ulp of x^7
  auto f = counted([](double x) { return std::pow(x, 7); }, [](double x) { return 7 * std::pow(x, 6); });
  double x = 1e30;
  ASSERT_TRUE(solve_increasing(f, kTarget, 0.0, 1e30, kRelativeTolerance * kTarget, x));
  EXPECT_LE(f.calls, kFewSteps);
  EXPECT_NEAR(x / kRoot, 1.0, kRelativeTolerance);
}

TEST(SolveIncreasing, NearlyLinearMappingConvergesQuadratically) {
  // f = x + 0.1 x^3, root 0.8 (f(0.8) = 0.8512), from the identity guess
  // x = 0.8512: errors 5e-2, 3e-3, 1e-5, 1e-10, then below the tolerance.
  constexpr double kRoot = 0.8, kTolerance = 1e-14;
  constexpr int kQuadraticSteps = 5;
  const double target = kRoot + 0.1 * kRoot * kRoot * kRoot;
  auto f = counted([](double x) { return x + 0.1 * x * x * x; }, [](double x) { return 1 + 0.3 * x * x; });
  double x = target;
  ASSERT_TRUE(solve_increasing(f, target, 0.0, 10.0, kTolerance, x));
  EXPECT_LE(f.calls, kQuadraticSteps);
  EXPECT_NEAR(x, kRoot, 10 * kTolerance);  // f' = 1.19 at the root
}

TEST(SolveIncreasing, RootNextToTheFoldStaysInsideTheBracket) {
  // f = 3x - x^3 folds at x = 1 (f' = 0, f = 2). For f = 2 - 3e-12 the root
  // is 1 - 1e-6 (2 - f = (1 - x)^2 (2 + x) = 1e-12 (3 - 1e-6)), where
  // f' = 6e-6: a plain step from the guess overshoots past the fold.
  constexpr double kDistance = 1e-6;
  const double root = 1 - kDistance, target = 3 * root - root * root * root;
  constexpr double kTolerance = 1e-15;
  auto f = counted([](double x) { return 3 * x - x * x * x; }, [](double x) { return 3 - 3 * x * x; });
  double x = target;
  ASSERT_TRUE(solve_increasing(f, target, 0.0, 1.0, kTolerance, x));
  EXPECT_LE(x, 1.0);
  EXPECT_NEAR(x, root, kTolerance / (3 * kDistance) + 4 * kEps);  // |f - target| / f'(root)
}

TEST(SolveIncreasing, TargetBeyondTheBracketIsReportedAsFailure) {
  auto f = counted([](double x) { return x; }, [](double) { return 1.0; });
  double x = 0.5;
  EXPECT_FALSE(solve_increasing(f, 2.0, 0.0, 1.0, 1e-12, x));
}

// --- Every iterative model, along meridians up to the validity boundary ---

using IterativeModels = ::testing::Types<conica::UCMD<double>, conica::Pinhole<double>, conica::KannalaBrandt4<double>,
                                         conica::SplinedEUCM<double>>;

template <typename Model>
class IterativeUnprojection : public ::testing::Test {};
TYPED_TEST_SUITE(IterativeUnprojection, IterativeModels, ModelName);

constexpr int kMeridians = 8;
constexpr int kUniformSteps = 400;
// Angles below the boundary approached geometrically, 1e-2 down to 1e-7 rad
// (a pinhole ray lands 1e7 focal lengths out). Not closer: at a fold the image
// radius changes by ~ (angle to the fold)^2, so rays within sqrt(eps) ~ 1e-8
// rad of it share their pixel with the fold itself.
constexpr int kFirstApproachExponent = 2, kLastApproachExponent = 7;

/// Angles from the axis to just below `boundary`, uniform then geometric.
inline std::vector<double> angles_up_to(double boundary) {
  std::vector<double> out;
  for (int i = 0; i < kUniformSteps; ++i) out.push_back(boundary * i / kUniformSteps);
  for (int e = kFirstApproachExponent; e <= kLastApproachExponent; ++e) out.push_back(boundary - std::pow(10.0, -e));
  return out;
}

TYPED_TEST(IterativeUnprojection, RoundTripsAlongEveryMeridianUpToTheBoundary) {
  using Model = TypeParam;
  for (const Sample& s : SamplesOf<Model>::get()) {
    const Model cam = make_model<Model>(s);
    Failures failures;
    int n_valid = 0;
    for (int k = 0; k < kMeridians; ++k) {
      const double phi = 2 * kPi * (k + 0.3) / kMeridians;
      for (double theta : angles_up_to(boundary_angle(cam, phi))) {
        const Vec3d d = meridian_point(theta, phi);
        Vec2d uv, back;
        Vec3d ray;
        if (!cam.project(d, uv)) continue;
        ++n_valid;
        if (!cam.unproject(uv, ray)) {
          failures.add("theta=", theta, " phi=", phi, " projects to uv=", str(uv), " which does not unproject");
          continue;
        }
        // The ray must be the direction (to the fold's conditioning) and lie
        // inside the valid region: a solver that stops on the edge of its
        // bracket (theta_max) gives a ray that no longer projects. (The pixel
        // of that ray is not compared: 1e7 focal lengths out a ray rounded
        // to 1e-16 rad moves its pixel by more than the solver's tolerance.)
        const double angle_error = angle_between(ray, d), angle_allowed = angle_tolerance(cam, d, uv);
        if (!(angle_error <= angle_allowed) || !cam.project(ray, back)) {
          failures.add("theta=", theta, " phi=", phi, " uv=", str(uv), " ray=", str(ray), " angle error ", angle_error,
                       " rad (allowed ", angle_allowed, "), reprojects to ", str(back));
        }
      }
    }
    EXPECT_EQ(failures.count, 0) << s.name << ": " << failures;
    EXPECT_GT(n_valid, kMeridians * kUniformSteps / 2) << s.name;
  }
}

// --- Parameters as Jets: d ray / d params against central differences ------

constexpr double kNumericTolerance = 1e-6;  // relative, per column (issue 2), as the other Jacobian tests
constexpr double kFirstParamStep = 1e-2;    // of max(|p|, 1), as jacobian_numeric_test.cpp
constexpr int kPointStride = 4;             // every 4th Jacobian point keeps the Ridders tableaux cheap
constexpr double kResolutionFactor = 10;    // of a ray's resolution by the unprojection's tolerance

TYPED_TEST(IterativeUnprojection, JetParameterDerivativesMatchCentralDifferences) {
  using Model = TypeParam;
  constexpr int N = Model::kNumParams;
  using J = ChunkJet<N>;
  using JetModel = conica::WithScalar<Model, J>;
  for (const Sample& s : SamplesOf<Model>::get()) {
    const typename Model::Params params = params_of<Model>(s);
    const Model cam(params);
    Failures failures;
    const std::vector<JacobianPoint> points = jacobian_points(cam);
    for (std::size_t i = 0; i < points.size(); i += kPointStride) {
      Vec2d uv;
      Eigen::MatrixXd automatic(3, N);
      bool round_trip = cam.project(points[i].X, uv);
      for (int first = 0; first < N && round_trip; first += J::DIMENSION) {
        const JetModel jet_cam(chunk_jet_params<JetModel>(params, first));
        conica::Vec3<J> ray_jet;
        round_trip = jet_cam.unproject(conica::Vec2<J>(J(uv[0]), J(uv[1])), ray_jet);
        for (int r = 0; r < 3; ++r) {
          automatic.row(r).segment(first, chunk_size<J>(first, N)) =
              ray_jet[r].v.head(chunk_size<J>(first, N)).transpose();
        }
      }
      if (!round_trip) {
        failures.add("X=", str(points[i].X), " does not round-trip with Jet parameters");
        continue;
      }
      Eigen::VectorXd error;
      const Eigen::MatrixXd numeric = ridders_jacobian(
          [&](const Eigen::VectorXd& q) {
            Vec3d ray;
            Model(typename Model::Params(q)).unproject(uv, ray);
            return ray;
          },
          Eigen::VectorXd(params), kFirstParamStep * params.cwiseAbs().cwiseMax(1.0), error);
      const std::string where = text("uv=", str(uv), " (X=", str(points[i].X), ")");
      if (numeric.hasNaN() || error.hasNaN() || error.maxCoeff() > kNumericTolerance * numeric.cwiseAbs().maxCoeff()) {
        failures.add(where, " no numeric reference: error estimates ", str(error));
      } else {
        // A central difference of an iterative unprojection cannot see a ray
        // change below its convergence tolerance (kUnprojectTolerancePx over
        // the focal length): eucm_spline's control values that weigh a few
        // 1e-9 at a point have derivatives there below that resolution.
        const Eigen::VectorXd steps = kFirstParamStep * params.cwiseAbs().cwiseMax(1.0);
        const double resolution =
            kResolutionFactor * conica::detail::kUnprojectTolerancePx / std::min(params[0], params[1]);
        compare_jacobians(automatic, numeric, kNumericTolerance, error + (resolution / steps.array()).matrix(), where,
                          failures);
      }
    }
    EXPECT_EQ(failures.count, 0) << s.name << ": " << failures;
  }
}

}  // namespace
}  // namespace conica_test
