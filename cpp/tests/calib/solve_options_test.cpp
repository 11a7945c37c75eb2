// The options of conica::calib::solve_calibration, on the paper's EUCM lens:
// fixed parameters, the model's bounds, fixed poses, and the covariance
// (zero for fixed parameters, scaled by the residual variance, refused when
// rank deficient).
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
using conica::calib::CalibrationResult;
using conica::calib::Loss;
using conica::calib::Pose;
using conica::calib::SolverOptions;

constexpr int kFrames = 20;
constexpr double kParamRelTolerance = 1e-6, kPoseTolerance = 1e-9;

class SolveOptionsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cam_ = CameraFor<EUCM<double>>::get();
    exact_ = make_views(EUCM<double>(to_params<EUCM<double>>(cam_.truth)), cam_.width, cam_.height, kFrames, 41);
    options_.loss = Loss::kNone;
    options_.threads = 1;
  }
  CalibrationResult solve(const SyntheticViews& v, const std::vector<double>& params,
                          const std::vector<Pose>& poses) const {
    return conica::calib::solve_calibration("eucm", params, v.target, v.observations, poses, options_);
  }

  CalibCamera cam_;
  SyntheticViews exact_;
  SolverOptions options_;
};

TEST_F(SolveOptionsTest, FixedParametersKeepTheirStartValue) {
  options_.fixed = {"beta", "u0"};
  const CalibrationResult r = solve(exact_, cam_.start, perturbed(exact_.poses, 42));
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_EQ(r.params[5], cam_.start[5]);  // bit for bit
  EXPECT_EQ(r.params[2], cam_.start[2]);
  EXPECT_NE(r.params[0], cam_.start[0]);  // the free ones moved
  ASSERT_TRUE(r.covariance.has_value()) << r.covariance_message;
  for (int i : {2, 5}) {
    EXPECT_EQ(r.covariance->row(i).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(r.covariance->col(i).cwiseAbs().maxCoeff(), 0.0);
  }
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
      const double eta = alpha * std::sqrt(beta * (X.x() * X.x() + X.y() * X.y()) + X.z() * X.z()) + (1 - alpha) * X.z();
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
  const CalibrationResult r = solve(views, start, views.poses);
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_EQ(r.params[4], EUCM<double>::kUpperBounds[4]);
}

TEST_F(SolveOptionsTest, FixedPosesStayAndTheIntrinsicsConverge) {
  options_.fix_poses = true;
  const CalibrationResult r = solve(exact_, cam_.start, exact_.poses);
  ASSERT_TRUE(r.converged) << r.message;
  for (std::size_t j = 0; j < exact_.poses.size(); ++j) {
    EXPECT_LT(r.poses[j].q_cam_board.angularDistance(exact_.poses[j].q_cam_board), kPoseTolerance);
    EXPECT_EQ(r.poses[j].t_cam_board, exact_.poses[j].t_cam_board);
  }
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(r.params[i], cam_.truth[i], kParamRelTolerance * cam_.truth[i]);
}

// The cross-validation use: intrinsics all fixed, poses re-fitted.
TEST_F(SolveOptionsTest, AllIntrinsicsFixedFitsThePosesOnly) {
  options_.fixed = {"fu", "fv", "u0", "v0", "alpha", "beta"};
  const CalibrationResult r = solve(exact_, cam_.truth, perturbed(exact_.poses, 44));
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_EQ(r.params, cam_.truth);
  for (std::size_t j = 0; j < exact_.poses.size(); ++j) {
    EXPECT_LT((r.poses[j].t_cam_board - exact_.poses[j].t_cam_board).norm(), 1e-6 * exact_.poses[j].t_cam_board.norm());
  }
  ASSERT_TRUE(r.covariance.has_value());
  EXPECT_EQ(r.covariance->cwiseAbs().maxCoeff(), 0.0);
}

// Doubling the same noise draws doubles the errors and the residual sigma:
// the covariance, scaled by sigma^2 = 2 cost / (2 M - dof), grows 4 times.
TEST_F(SolveOptionsTest, CovarianceScalesWithTheResidualVariance) {
  constexpr double kRatioTolerance = 0.05;  // J changes a little with the solution
  const SyntheticViews noisy1 = make_views(EUCM<double>(to_params<EUCM<double>>(cam_.truth)), cam_.width, cam_.height,
                                           kFrames, 41, 0.3);
  SyntheticViews noisy2 = noisy1;
  for (std::size_t k = 0; k < noisy2.observations.size(); ++k) {
    noisy2.observations[k].uv += noisy1.observations[k].uv - exact_.observations[k].uv;
  }
  const CalibrationResult r1 = solve(noisy1, cam_.start, perturbed(exact_.poses, 45));
  const CalibrationResult r2 = solve(noisy2, cam_.start, perturbed(exact_.poses, 45));
  ASSERT_TRUE(r1.covariance && r2.covariance) << r1.covariance_message << " / " << r2.covariance_message;
  for (int i = 0; i < 6; ++i) EXPECT_NEAR((*r2.covariance)(i, i) / (*r1.covariance)(i, i), 4.0, 4.0 * kRatioTolerance);
  const Eigen::MatrixXd& c = *r1.covariance;
  EXPECT_LT((c - c.transpose()).cwiseAbs().maxCoeff(), 1e-12 * c.cwiseAbs().maxCoeff());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(c).eigenvalues().minCoeff(), 0.0);
}

// One fronto-parallel view of a plain pinhole: focal length and distance, and
// principal point and lateral shift, trade off exactly.
TEST(SolveCovariance, RankDeficiencyIsReportedNotReturned) {
  conica::Pinhole<double>::Params p;
  p << 800, 800, 640, 480, 0, 0, 0, 0, 0, 0, 0, 0;
  const conica::Pinhole<double> camera(p);
  const conica::calib::Target target = checkerboard();
  Pose pose;
  pose.t_cam_board = Eigen::Vector3d(-0.1, -0.06, 0.5);
  std::vector<conica::calib::Observation> observations;
  for (int i = 0; i < static_cast<int>(target.points.size()); ++i) {
    Eigen::Vector2d uv;
    ASSERT_TRUE(camera.project(target.points[i] + pose.t_cam_board, uv));
    observations.push_back({0, 0, i, uv + Eigen::Vector2d(0.1 * std::sin(i), 0.1 * std::cos(i))});
  }
  SolverOptions options;
  options.fixed = {"k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"};
  options.threads = 1;
  const std::vector<double> start(p.data(), p.data() + p.size());
  const CalibrationResult r = conica::calib::solve_calibration("pinhole", start, target, observations, {pose}, options);
  EXPECT_FALSE(r.covariance.has_value());
  EXPECT_NE(r.covariance_message.find("rank deficient"), std::string::npos) << r.covariance_message;
}

TEST_F(SolveOptionsTest, NoCovarianceWhenNotAsked) {
  options_.compute_covariance = false;
  const CalibrationResult r = solve(exact_, cam_.truth, exact_.poses);
  EXPECT_FALSE(r.covariance.has_value());
  EXPECT_NE(r.covariance_message.find("not computed"), std::string::npos);
}

}  // namespace
}  // namespace conica_calib_test
