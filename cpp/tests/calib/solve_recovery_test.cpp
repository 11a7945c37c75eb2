// conica::calib::solve_calibration recovers a known camera, for every model:
// from exact corners to the truth, and from noisy corners to within its own
// reported standard deviations.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "calib_cameras.hpp"
#include "calib_test_support.hpp"
#include "conica/calib/solve.hpp"
#include "synthetic_views.hpp"

namespace conica_calib_test {
namespace {

using conica::calib::CalibrationResult;
using conica::calib::Loss;
using conica::calib::SolverOptions;

constexpr int kFrames = 20;
// Exact corners: the optimum is the truth, and Ceres stops once its steps are
// ~1e-8 of the parameters, past which Gauss-Newton's quadratic convergence
// leaves errors far below these.
constexpr double kParamRelTolerance = 1e-6, kPoseRelTolerance = 1e-6, kRotationTolerance = 1e-6;
constexpr double kExactRmsPx = 1e-6;

double rms(const CalibrationResult& r) {
  double sum = 0;
  for (const auto& e : r.residuals) sum += e.squaredNorm();
  return std::sqrt(sum / (2.0 * r.residuals.size()));
}

template <typename Camera>
class SolveRecoveryTest : public ::testing::Test {};
TYPED_TEST_SUITE(SolveRecoveryTest, ModelTypes, ModelName);

TYPED_TEST(SolveRecoveryTest, ExactCornersFromAPerturbedStartGiveTheTruth) {
  using Camera = TypeParam;
  const CalibCamera cam = CameraFor<Camera>::get();
  const SyntheticViews views = make_views(Camera(to_params<Camera>(cam.truth)), cam.width, cam.height, kFrames, 21);
  SolverOptions options;
  options.fixed = cam.fixed;
  options.loss = Loss::kNone;
  options.threads = 1;
  const CalibrationResult r = conica::calib::solve_calibration(Camera::kName, cam.start, views.target,
                                                               views.observations, perturbed(views.poses, 22), options);
  ASSERT_TRUE(r.converged) << r.message;
  for (int i = 0; i < Camera::kNumParams; ++i) {
    EXPECT_NEAR(r.params[i], cam.truth[i], kParamRelTolerance * std::abs(cam.truth[i])) << Camera::kParamNames[i];
  }
  for (std::size_t j = 0; j < views.poses.size(); ++j) {
    EXPECT_LT(r.poses[j].q_cam_board.angularDistance(views.poses[j].q_cam_board), kRotationTolerance) << j;
    EXPECT_LT((r.poses[j].t_cam_board - views.poses[j].t_cam_board).norm(),
              kPoseRelTolerance * views.poses[j].t_cam_board.norm())
        << j;
  }
  EXPECT_LT(rms(r), kExactRmsPx);
  EXPECT_LT(r.final_cost, r.initial_cost);
}

// One noise draw (sigma 0.3 px): every free parameter within 3 of its
// reported standard deviations (a 3-sigma bound fails ~0.3 % of the time per
// parameter for a correct covariance), and the residual RMS near 0.3 px.
TYPED_TEST(SolveRecoveryTest, NoisyCornersGiveErrorsWithinTheReportedDeviations) {
  using Camera = TypeParam;
  constexpr double kNoisePx = 0.3, kMaxZ = 3.0, kRmsRelTolerance = 0.1;
  const CalibCamera cam = CameraFor<Camera>::get();
  const SyntheticViews views =
      make_views(Camera(to_params<Camera>(cam.truth)), cam.width, cam.height, kFrames, 31, kNoisePx);
  SolverOptions options;
  options.fixed = cam.fixed;
  options.threads = 1;
  options.loss_scale_px = 1.0;
  const CalibrationResult r = conica::calib::solve_calibration(Camera::kName, cam.start, views.target,
                                                               views.observations, perturbed(views.poses, 32), options);
  ASSERT_TRUE(r.converged) << r.message;
  ASSERT_TRUE(r.covariance.has_value()) << r.covariance_message;
  for (int i = 0; i < Camera::kNumParams; ++i) {
    const double sd = std::sqrt((*r.covariance)(i, i));
    if (sd == 0.0) continue;  // fixed
    EXPECT_LT(std::abs(r.params[i] - cam.truth[i]) / sd, kMaxZ)
        << Camera::kParamNames[i] << " = " << r.params[i] << " +- " << sd << ", truth " << cam.truth[i];
  }
  EXPECT_NEAR(rms(r), kNoisePx, kRmsRelTolerance * kNoisePx);
}

}  // namespace
}  // namespace conica_calib_test
