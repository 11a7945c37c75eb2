// conica::calib::solve recovers a known camera, for every model: from exact
// corners to the truth, and from noisy corners to within its own reported
// standard deviations.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "calib_cameras.hpp"
#include "calib_test_support.hpp"
#include "conica/calib/solve.hpp"
#include "synthetic_views.hpp"

namespace conica_calib_test {
namespace {

using conica::calib::Loss;
using conica::calib::Problem;
using conica::calib::Solution;
using conica::calib::SolveOptions;

constexpr int kFrames = 20;
// Exact corners: the optimum is the truth, and Ceres stops once its steps are
// ~1e-8 of the parameters, past which Gauss-Newton's quadratic convergence
// leaves errors far below these.
// Parameters: relative, and absolute for a zero truth (
// eucm_spline's control values, in pixels).
constexpr double kParamRelTolerance = 1e-6, kPoseRelTolerance = 1e-6, kRotationTolerance = 1e-6;
constexpr double kExactRmsPx = 1e-6;

/// The observations of `views` whose target point, bent by `bows` (one bow,
/// or one per bow group), `truth` projects, at the pixel it projects to.
template <typename Camera, typename Bows>
std::vector<conica::calib::Observation> bent_observations(const SyntheticViews& views, const Camera& truth,
                                                          const Bows& bows) {
  std::vector<conica::calib::Observation> bent;
  for (conica::calib::Observation o : views.observations) {
    const Eigen::Vector3d X = views.target.point(o.point, bows);
    if (truth.project(conica::transform_point(views.poses[o.frame], X), o.uv)) bent.push_back(o);
  }
  return bent;
}

template <typename Camera>
class SolveRecoveryTest : public ::testing::Test {};
TYPED_TEST_SUITE(SolveRecoveryTest, ModelTypes, ModelName);

// A board bowed by mrcal's parabolic warp, 1.5 mm and -1 mm on 200 x 125 mm:
// its exact corners, solved from a flat start, give the camera and the bow.
TYPED_TEST(SolveRecoveryTest, ExactCornersOfABowedBoardGiveTheTruthAndTheBow) {
  using Camera = TypeParam;
  const CalibCamera cam = CameraFor<Camera>::get();
  SyntheticViews views = make_views(typed_camera<Camera>(cam.truth), cam.width, cam.height, kFrames, 23);
  const conica::calib::Bow bow(0.0015, -0.001);
  views.target.bow_basis = parabolic_basis(views.target.points);
  const Camera truth(to_params<Camera>(cam.truth));
  views.observations = bent_observations(views, truth, bow);
  Problem problem =
      single_camera_problem(typed_camera<Camera>(cam.start), cam.fixed, views, perturbed(views.poses, 24));
  problem.targets[0].solve_bow = true;
  SolveOptions options;
  options.loss = Loss::kNone;
  const Solution r = conica::calib::solve(problem, options);
  ASSERT_TRUE(r.converged) << r.message;
  expect_params_near<Camera>(r.cameras[0], cam.truth, kParamRelTolerance);
  ASSERT_EQ(r.bow.size(), 1u);
  ASSERT_EQ(r.bow[0].size(), 1u);
  EXPECT_LT((r.bow[0][0] - bow).norm(), 1e-8) << r.bow[0][0].transpose();
  EXPECT_LT(rms(r), kExactRmsPx);
  ASSERT_TRUE(r.bow_covariance[0][0].matrix.has_value()) << r.bow_covariance[0][0].message;
  EXPECT_EQ(r.bow_covariance[0][0].matrix->rows(), conica::calib::kBowSize);
}

// A cube corner of three boards that bow differently (1.5 mm to -1.2 mm on
// 160 x 120 mm boards): its exact corners, solved from flat, give the camera
// and each board's bow.
TYPED_TEST(SolveRecoveryTest, ExactCornersOfACubeCornerGiveTheTruthAndEachBoardsBow) {
  using Camera = TypeParam;
  const CalibCamera cam = CameraFor<Camera>::get();
  const Camera truth(to_params<Camera>(cam.truth));
  SyntheticViews views = make_views(truth, cam.width, cam.height, kFrames, 25, 0.0, cube_corner());
  const std::vector<conica::calib::Bow> bows = {conica::calib::Bow(0.0015, -0.001), conica::calib::Bow(-0.0012, 0.0008),
                                                conica::calib::Bow(0.0005, 0.0011)};
  views.observations = bent_observations(views, truth, bows);
  Problem problem =
      single_camera_problem(typed_camera<Camera>(cam.start), cam.fixed, views, perturbed(views.poses, 26));
  problem.targets[0].solve_bow = true;
  SolveOptions options;
  options.loss = Loss::kNone;
  const Solution r = conica::calib::solve(problem, options);
  ASSERT_TRUE(r.converged) << r.message;
  expect_params_near<Camera>(r.cameras[0], cam.truth, kParamRelTolerance);
  ASSERT_EQ(r.bow.size(), 1u);
  ASSERT_EQ(r.bow[0].size(), 3u);
  for (int g = 0; g < 3; ++g) {
    EXPECT_LT((r.bow[0][g] - bows[g]).norm(), 1e-8) << "board " << g << ": " << r.bow[0][g].transpose();
    ASSERT_TRUE(r.bow_covariance[0][g].matrix.has_value()) << r.bow_covariance[0][g].message;
    EXPECT_EQ(r.bow_covariance[0][g].matrix->rows(), conica::calib::kBowSize);
  }
  EXPECT_LT(rms(r), kExactRmsPx);
}

// The same corners with the bow held (a rigid target) fit worse: the bow is
// what the residuals needed.
TYPED_TEST(SolveRecoveryTest, ARigidTargetCannotFitABowedBoard) {
  using Camera = TypeParam;
  const CalibCamera cam = CameraFor<Camera>::get();
  SyntheticViews views = make_views(typed_camera<Camera>(cam.truth), cam.width, cam.height, kFrames, 23);
  const Camera truth(to_params<Camera>(cam.truth));
  const std::vector<conica::calib::BowBasis> basis = parabolic_basis(views.target.points);
  for (conica::calib::Observation& o : views.observations) {
    const Eigen::Vector3d X = views.target.points[o.point] + basis[o.point] * conica::calib::Bow(0.0015, -0.001);
    ASSERT_TRUE(truth.project(conica::transform_point(views.poses[o.frame], X), o.uv));
  }
  const Problem problem =
      single_camera_problem(typed_camera<Camera>(cam.start), cam.fixed, views, perturbed(views.poses, 24));
  SolveOptions options;
  options.loss = Loss::kNone;
  const Solution r = conica::calib::solve(problem, options);
  EXPECT_EQ(r.bow[0][0], conica::calib::Bow::Zero());
  EXPECT_FALSE(r.bow_covariance[0][0].matrix.has_value());
  EXPECT_GT(rms(r), 100 * kExactRmsPx);
}

TYPED_TEST(SolveRecoveryTest, ExactCornersFromAPerturbedStartGiveTheTruth) {
  using Camera = TypeParam;
  const CalibCamera cam = CameraFor<Camera>::get();
  const SyntheticViews views = make_views(typed_camera<Camera>(cam.truth), cam.width, cam.height, kFrames, 21);
  const Problem problem =
      single_camera_problem(typed_camera<Camera>(cam.start), cam.fixed, views, perturbed(views.poses, 22));
  SolveOptions options;
  options.loss = Loss::kNone;
  options.threads = 1;
  const Solution r = conica::calib::solve(problem, options);
  ASSERT_TRUE(r.converged) << r.message;
  expect_params_near<Camera>(r.cameras[0], cam.truth, kParamRelTolerance);
  ASSERT_EQ(r.T_rig_target.size(), views.poses.size());
  for (std::size_t j = 0; j < views.poses.size(); ++j) {
    ASSERT_TRUE(r.T_rig_target[j].has_value()) << j;
    EXPECT_LT(rotation_distance(*r.T_rig_target[j], views.poses[j]), kRotationTolerance) << j;
    EXPECT_LT((conica::pose_translation(*r.T_rig_target[j]) - conica::pose_translation(views.poses[j])).norm(),
              kPoseRelTolerance * conica::pose_translation(views.poses[j]).norm())
        << j;
  }
  EXPECT_EQ(r.T_cam_rig[0], conica::identity_pose());
  ASSERT_EQ(r.residuals.size(), views.observations.size());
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
      make_views(typed_camera<Camera>(cam.truth), cam.width, cam.height, kFrames, 31, kNoisePx);
  const Problem problem =
      single_camera_problem(typed_camera<Camera>(cam.start), cam.fixed, views, perturbed(views.poses, 32));
  SolveOptions options;
  options.threads = 1;
  options.loss_scale_px = 1.0;
  const Solution r = conica::calib::solve(problem, options);
  ASSERT_TRUE(r.converged) << r.message;
  ASSERT_EQ(r.covariance.size(), 1u);
  ASSERT_TRUE(r.covariance[0].matrix.has_value()) << r.covariance[0].message;
  const Eigen::MatrixXd& cov = *r.covariance[0].matrix;
  ASSERT_EQ(cov.rows(), Camera::kNumParams);
  const std::vector<double> params = params_of(r.cameras[0]);
  for (int i = 0; i < Camera::kNumParams; ++i) {
    const double sd = std::sqrt(cov(i, i));
    if (sd == 0.0) continue;  // fixed
    EXPECT_LT(std::abs(params[i] - cam.truth[i]) / sd, kMaxZ)
        << Camera::kParamNames[i] << " = " << params[i] << " +- " << sd << ", truth " << cam.truth[i];
  }
  EXPECT_NEAR(rms(r), kNoisePx, kRmsRelTolerance * kNoisePx);
}

}  // namespace
}  // namespace conica_calib_test
