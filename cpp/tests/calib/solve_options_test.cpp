// The options of conica::calib::solve, on the paper's EUCM lens: fixed
// parameters, the model's bounds, every intrinsic fixed (only the poses
// move), posed views without used observations, the `use` mask, and the
// covariance (zero for fixed parameters, scaled by the residual variance,
// refused when rank deficient).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <vector>

#include "calib_cameras.hpp"
#include "calib_test_support.hpp"
#include "conica/calib/solve.hpp"
#include "synthetic_views.hpp"

namespace conica_calib_test {
namespace {

using conica::EUCM;
using conica::calib::Loss;
using conica::calib::Problem;
using conica::calib::Solution;
using conica::calib::SolveOptions;

constexpr int kFrames = 20;
constexpr double kParamRelTolerance = 1e-6;

class SolveOptionsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cam_ = CameraFor<EUCM<double>>::get();
    exact_ = make_views(typed_camera<EUCM<double>>(cam_.truth), cam_.width, cam_.height, kFrames, 41);
    options_.loss = Loss::kNone;
    options_.threads = 1;
  }
  Solution solve(const SyntheticViews& v, const std::vector<double>& params, const std::vector<Pose>& poses,
                 const std::vector<std::string>& fixed = {}, const std::vector<bool>& use = {}) const {
    return conica::calib::solve(single_camera_problem(typed_camera<EUCM<double>>(params), fixed, v, poses), options_,
                                use);
  }

  CalibCamera cam_;
  SyntheticViews exact_;
  SolveOptions options_;
};

TEST_F(SolveOptionsTest, FixedParametersKeepTheirStartValue) {
  const Solution r = solve(exact_, cam_.start, perturbed(exact_.poses, 42), {"beta", "u0"});
  ASSERT_TRUE(r.converged) << r.message;
  const std::vector<double> params = params_of(r.cameras[0]);
  EXPECT_EQ(params[5], cam_.start[5]);  // bit for bit
  EXPECT_EQ(params[2], cam_.start[2]);
  EXPECT_NE(params[0], cam_.start[0]);  // the free ones moved
  ASSERT_TRUE(r.covariance[0].matrix.has_value()) << r.covariance[0].message;
  const Eigen::MatrixXd& cov = *r.covariance[0].matrix;
  for (int i : {2, 5}) {
    EXPECT_EQ(cov.row(i).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(cov.col(i).cwiseAbs().maxCoeff(), 0.0);
  }
  EXPECT_GT(cov(0, 0), 0.0);
}

// Corners made by eq. 11 with alpha = 1.05, beyond EUCM's upper bound 1: the
// constrained optimum sits exactly on the bound.
TEST_F(SolveOptionsTest, TheModelsBoundsHoldAtTheirLimit) {
  struct BeyondBound {  // eq. 11 with alpha outside [0, 1]; aims with a valid EUCM
    EUCM<double>::Params p;
    EUCM<double> aim;
    const EUCM<double>::Params& params() const { return p; }
    bool unproject(const Eigen::Vector2d& uv, Eigen::Vector3d& ray) const { return aim.unproject(uv, ray); }
    bool project(const Eigen::Vector3d& X, Eigen::Vector2d& uv) const {
      const double alpha = p[4], beta = p[5];
      const double eta =
          alpha * std::sqrt(beta * (X.x() * X.x() + X.y() * X.y()) + X.z() * X.z()) + (1 - alpha) * X.z();
      if (!(X.z() > 0 && eta > 0)) return false;
      uv = Eigen::Vector2d(p[0] * X.x() / eta + p[2], p[1] * X.y() / eta + p[3]);
      return true;
    }
  };
  EUCM<double>::Params p = to_params<EUCM<double>>(cam_.truth), aim = p;
  p[4] = 1.05;
  aim[4] = 1.0;
  const SyntheticViews views = make_views(BeyondBound{p, EUCM<double>(aim)}, cam_.width, cam_.height, kFrames, 43);
  std::vector<double> start = cam_.truth;
  start[4] = 0.9;
  const Solution r = solve(views, start, views.poses);
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_EQ(params_of(r.cameras[0])[4], EUCM<double>::kUpperBounds[4]);
}

// The cross-validation use: intrinsics all fixed, only the poses move (from a
// perturbed start to the truth); the covariance is zero.
TEST_F(SolveOptionsTest, AllIntrinsicsFixedFitsThePosesOnly) {
  const std::vector<Pose> start = perturbed(exact_.poses, 44);
  const Solution r = solve(exact_, cam_.truth, start, {"fu", "fv", "u0", "v0", "alpha", "beta"});
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_EQ(params_of(r.cameras[0]), cam_.truth);
  for (std::size_t j = 0; j < exact_.poses.size(); ++j) {
    ASSERT_TRUE(r.T_rig_target[j].has_value());
    const Pose& got = *r.T_rig_target[j];
    EXPECT_GT(rotation_distance(start[j], exact_.poses[j]), 0.01);  // the start was off ...
    EXPECT_LT(rotation_distance(got, exact_.poses[j]), 1e-6);       // ... and the pose moved to the truth
    EXPECT_LT((conica::pose_translation(got) - conica::pose_translation(exact_.poses[j])).norm(),
              1e-6 * conica::pose_translation(exact_.poses[j]).norm());
  }
  ASSERT_TRUE(r.covariance[0].matrix.has_value()) << r.covariance[0].message;
  EXPECT_EQ(r.covariance[0].matrix->cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(r.covariance[0].message, "all intrinsics are fixed");
}

// A posed view whose observations are all left out by `use` is not solved:
// its pose comes back as it went in, and its residuals are still reported.
TEST_F(SolveOptionsTest, AViewWithoutUsedObservationsKeepsItsPose) {
  const std::vector<Pose> start = perturbed(exact_.poses, 46);
  std::vector<bool> use(exact_.observations.size(), true);
  for (std::size_t k = 0; k < use.size(); ++k) use[k] = exact_.observations[k].frame != 3;
  const Solution r = solve(exact_, cam_.start, start, {}, use);
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_LT((*r.T_rig_target[3] - start[3]).cwiseAbs().maxCoeff(), 1e-15);  // only normalised again
  EXPECT_LT(rotation_distance(*r.T_rig_target[4], exact_.poses[4]), 1e-6);
  for (std::size_t k = 0; k < use.size(); ++k) {
    ASSERT_TRUE(r.residuals[k].allFinite()) << k;
    if (exact_.observations[k].frame == 3) {
      EXPECT_GT(r.residuals[k].norm(), 1.0);  // at the perturbed pose
    }
  }
  const std::vector<double> params = params_of(r.cameras[0]);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(params[i], cam_.truth[i], kParamRelTolerance * cam_.truth[i]);
}

// `use` leaves out observations: wrong corners that are not used do not move
// the solution.
TEST_F(SolveOptionsTest, UnusedObservationsDoNotAffectTheSolution) {
  SyntheticViews corrupted = exact_;
  std::vector<bool> use(corrupted.observations.size(), true);
  for (std::size_t k = 0; k < use.size(); k += 17) {
    corrupted.observations[k].uv += Eigen::Vector2d(30, -20);
    use[k] = false;
  }
  const Solution r = solve(corrupted, cam_.start, perturbed(exact_.poses, 47), {}, use);
  ASSERT_TRUE(r.converged) << r.message;
  const std::vector<double> params = params_of(r.cameras[0]);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(params[i], cam_.truth[i], kParamRelTolerance * cam_.truth[i]);
  for (std::size_t k = 0; k < use.size(); k += 17) EXPECT_NEAR(r.residuals[k].norm(), std::hypot(30.0, 20.0), 1e-4);
}

// Doubling the same noise draws doubles the errors and the residual sigma:
// the covariance, scaled by sigma^2 = 2 cost / (2 M - dof), grows 4 times.
TEST_F(SolveOptionsTest, CovarianceScalesWithTheResidualVariance) {
  constexpr double kRatioTolerance = 0.05;  // J changes a little with the solution
  const SyntheticViews noisy1 =
      make_views(typed_camera<EUCM<double>>(cam_.truth), cam_.width, cam_.height, kFrames, 41, 0.3);
  SyntheticViews noisy2 = noisy1;
  for (std::size_t k = 0; k < noisy2.observations.size(); ++k) {
    noisy2.observations[k].uv += noisy1.observations[k].uv - exact_.observations[k].uv;
  }
  const Solution r1 = solve(noisy1, cam_.start, perturbed(exact_.poses, 45));
  const Solution r2 = solve(noisy2, cam_.start, perturbed(exact_.poses, 45));
  ASSERT_TRUE(r1.covariance[0].matrix && r2.covariance[0].matrix)
      << r1.covariance[0].message << " / " << r2.covariance[0].message;
  const Eigen::MatrixXd &c1 = *r1.covariance[0].matrix, &c2 = *r2.covariance[0].matrix;
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(c2(i, i) / c1(i, i), 4.0, 4.0 * kRatioTolerance);
  EXPECT_LT((c1 - c1.transpose()).cwiseAbs().maxCoeff(), 1e-12 * c1.cwiseAbs().maxCoeff());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(c1).eigenvalues().minCoeff(), 0.0);
}

// One fronto-parallel view of a plain pinhole: focal length and distance, and
// principal point and lateral shift, trade off exactly.
TEST(SolveCovariance, RankDeficiencyIsReportedNotReturned) {
  conica::Pinhole<double>::Params p;
  p << 800, 800, 640, 480, 0, 0, 0, 0, 0, 0, 0, 0;
  const conica::Pinhole<double> camera(p);
  SyntheticViews views;
  views.target = checkerboard();
  const Pose pose = conica::make_pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-0.1, -0.06, 0.5));
  views.poses = {pose};
  for (int i = 0; i < static_cast<int>(views.target.points.size()); ++i) {
    Eigen::Vector2d uv;
    ASSERT_TRUE(camera.project(views.target.points[i] + conica::pose_translation(pose), uv));
    views.observations.push_back({0, 0, 0, i, uv + Eigen::Vector2d(0.1 * std::sin(i), 0.1 * std::cos(i))});
  }
  SolveOptions options;
  options.threads = 1;
  const Solution r = conica::calib::solve(
      single_camera_problem(camera, {"k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"}, views, views.poses), options);
  EXPECT_FALSE(r.covariance[0].matrix.has_value());
  EXPECT_NE(r.covariance[0].message.find("rank deficient"), std::string::npos) << r.covariance[0].message;
}

TEST_F(SolveOptionsTest, NoCovarianceWhenNotAsked) {
  options_.compute_covariance = false;
  const Solution r = solve(exact_, cam_.truth, exact_.poses);
  EXPECT_FALSE(r.covariance[0].matrix.has_value());
  EXPECT_NE(r.covariance[0].message.find("not computed"), std::string::npos);
}

}  // namespace
}  // namespace conica_calib_test
