// conica::calib::solve on problems beyond one camera and one board: a rig of
// two cameras of different models (camera 1's T_cam_rig solved with both
// intrinsics), two targets with independent poses per frame, and both at
// once; exact corners from perturbed starts give the truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <vector>

#include "calib_cameras.hpp"
#include "calib_test_support.hpp"
#include "conica/calib/solve.hpp"
#include "synthetic_views.hpp"

namespace conica_calib_test {
namespace {

using conica::DoubleSphere;
using conica::EUCM;
using conica::KannalaBrandt4;
using conica::calib::CameraSetup;
using conica::calib::Loss;
using conica::calib::PointStatus;
using conica::calib::Problem;
using conica::calib::Solution;
using conica::calib::SolveOptions;

// Exact corners: as solve_recovery_test.cpp.
// Parameters: relative, and absolute for a zero truth (
// eucm_spline's control values, in pixels).
constexpr double kParamRelTolerance = 1e-6, kPoseRelTolerance = 1e-6, kRotationTolerance = 1e-6;
constexpr double kExactRmsPx = 1e-6;

/// Camera 1 of the rig: 10 cm to the side of camera 0, turned by 4 degrees.
Pose true_cam1_rig() {
  return conica::make_pose(Eigen::Quaterniond(Eigen::AngleAxisd(0.07, Eigen::Vector3d(0.2, 1.0, -0.3).normalized())),
                           Eigen::Vector3d(-0.1, 0.004, 0.002));
}

template <typename Camera>
RigCamera rig_camera(const Pose& T_cam_rig) {
  const CalibCamera c = CameraFor<Camera>::get();
  return {typed_camera<Camera>(c.truth), c.width, c.height, T_cam_rig};
}

template <typename Camera>
CameraSetup start_setup(const Pose& T_cam_rig) {
  const CalibCamera c = CameraFor<Camera>::get();
  return {typed_camera<Camera>(c.start), c.fixed, T_cam_rig};
}

/// The problem of `views` with these cameras and each posed view's start
/// moved by ~1 degree and 1 cm.
Problem rig_problem(const RigViews& views, std::vector<CameraSetup> cameras, unsigned seed) {
  Problem p;
  p.cameras = std::move(cameras);
  p.targets = views.targets;
  p.num_frames = views.num_frames;
  p.observations = views.observations;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  for (const auto& pose : views.T_rig_target) {
    p.T_rig_target.push_back(pose ? std::optional<Pose>(perturbed(*pose, rng, n)) : std::nullopt);
  }
  return p;
}

/// Drops camera c's observations of frame f.
void drop(RigViews& views, int camera, int frame) {
  auto& o = views.observations;
  o.erase(std::remove_if(o.begin(), o.end(), [&](const auto& x) { return x.camera == camera && x.frame == frame; }),
          o.end());
}

/// Drops view (frame, target): its observations and its pose.
void drop_view(RigViews& views, int frame, int target) {
  auto& o = views.observations;
  o.erase(std::remove_if(o.begin(), o.end(), [&](const auto& x) { return x.frame == frame && x.target == target; }),
          o.end());
  views.T_rig_target[frame * views.targets.size() + target].reset();
}

int count(const RigViews& views, int camera, int frame) {
  return static_cast<int>(std::count_if(views.observations.begin(), views.observations.end(),
                                        [&](const auto& x) { return x.camera == camera && x.frame == frame; }));
}

template <typename Camera>
void expect_intrinsics(const conica::AnyCamera<double>& got, const char* which) {
  const CalibCamera c = CameraFor<Camera>::get();
  ASSERT_TRUE(std::holds_alternative<Camera>(got)) << which;
  expect_params_near<Camera>(got, c.truth, kParamRelTolerance, std::string(which) + " ");
}

void expect_pose(const Pose& got, const Pose& truth, const std::string& which) {
  EXPECT_LT(rotation_distance(got, truth), kRotationTolerance) << which;
  EXPECT_LT((conica::pose_translation(got) - conica::pose_translation(truth)).norm(),
            kPoseRelTolerance * conica::pose_translation(truth).norm())
      << which;
}

void expect_views(const Solution& s, const RigViews& views) {
  ASSERT_EQ(s.T_rig_target.size(), views.T_rig_target.size());
  for (std::size_t v = 0; v < views.T_rig_target.size(); ++v) {
    ASSERT_EQ(s.T_rig_target[v].has_value(), views.T_rig_target[v].has_value()) << "view " << v;
    if (views.T_rig_target[v]) expect_pose(*s.T_rig_target[v], *views.T_rig_target[v], "view " + std::to_string(v));
  }
}

SolveOptions exact_options() {
  SolveOptions options;
  options.loss = Loss::kNone;
  options.threads = 1;
  return options;
}

// EUCM (camera 0, the rig frame) and double sphere (camera 1) on 14 frames;
// frames 0 and 2 seen by camera 0 only, 1 and 3 by camera 1 only, the rest
// by both.
class RigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    views_ = make_rig_views(
        {rig_camera<EUCM<double>>(conica::identity_pose()), rig_camera<DoubleSphere<double>>(true_cam1_rig())},
        {checkerboard()}, 14, 91);
    drop(views_, 1, 0);
    drop(views_, 1, 2);
    drop(views_, 0, 1);
    drop(views_, 0, 3);
  }
  RigViews views_;
};

TEST_F(RigTest, TheDataHaveFramesSeenByOneAndByBothCameras) {
  int both = 0;
  for (int f = 0; f < views_.num_frames; ++f) {
    const int n0 = count(views_, 0, f), n1 = count(views_, 1, f);
    if (f == 0 || f == 2) {
      EXPECT_TRUE(n0 == 54 && n1 == 0) << f;
    }
    if (f == 1 || f == 3) {
      EXPECT_TRUE(n0 == 0 && n1 == 54) << f;
    }
    both += n0 == 54 && n1 == 54;
  }
  EXPECT_GE(both, 6);
}

TEST_F(RigTest, ExactCornersFromAPerturbedStartGiveBothIntrinsicsAndTheExtrinsics) {
  std::mt19937 rng(92);
  std::normal_distribution<double> n(0.0, 1.0);
  const Pose cam1_start = perturbed(true_cam1_rig(), rng, n, 0.035, 0.02);  // 2 degrees, 2 cm
  const Problem problem = rig_problem(
      views_, {start_setup<EUCM<double>>(conica::identity_pose()), start_setup<DoubleSphere<double>>(cam1_start)}, 93);
  const Solution s = conica::calib::solve(problem, exact_options());
  ASSERT_TRUE(s.converged) << s.message;
  expect_intrinsics<EUCM<double>>(s.cameras[0], "camera 0");
  expect_intrinsics<DoubleSphere<double>>(s.cameras[1], "camera 1");
  EXPECT_EQ(s.T_cam_rig[0], conica::identity_pose());
  expect_pose(s.T_cam_rig[1], true_cam1_rig(), "T_cam1_rig");
  expect_views(s, views_);
  EXPECT_LT(rms(s), kExactRmsPx);
  ASSERT_EQ(s.covariance.size(), 2u);
  for (int c = 0; c < 2; ++c) EXPECT_TRUE(s.covariance[c].matrix.has_value()) << s.covariance[c].message;
}

// Noisy corners (0.3 px): each camera's covariance is its own, and every free
// parameter of both lies within 3 of its reported standard deviations.
TEST_F(RigTest, NoisyCornersGiveErrorsWithinEachCamerasDeviations) {
  constexpr double kNoisePx = 0.3, kMaxZ = 3.0;
  RigViews noisy = make_rig_views(
      {rig_camera<EUCM<double>>(conica::identity_pose()), rig_camera<DoubleSphere<double>>(true_cam1_rig())},
      {checkerboard()}, 14, 91, kNoisePx);
  const Problem problem = rig_problem(
      noisy, {start_setup<EUCM<double>>(conica::identity_pose()), start_setup<DoubleSphere<double>>(true_cam1_rig())},
      94);
  SolveOptions options = exact_options();
  options.loss = Loss::kHuber;
  const Solution s = conica::calib::solve(problem, options);
  ASSERT_TRUE(s.converged) << s.message;
  for (int c = 0; c < 2; ++c) {
    ASSERT_TRUE(s.covariance[c].matrix.has_value()) << s.covariance[c].message;
    const std::vector<double> params = params_of(s.cameras[c]);
    const std::vector<double> truth =
        c == 0 ? CameraFor<EUCM<double>>::get().truth : CameraFor<DoubleSphere<double>>::get().truth;
    ASSERT_EQ(s.covariance[c].matrix->rows(), static_cast<int>(truth.size()));
    for (std::size_t i = 0; i < truth.size(); ++i) {
      const double sd = std::sqrt((*s.covariance[c].matrix)(i, i));
      EXPECT_GT(sd, 0.0);
      EXPECT_LT(std::abs(params[i] - truth[i]) / sd, kMaxZ) << "camera " << c << " parameter " << i;
    }
  }
  EXPECT_LT((conica::pose_translation(s.T_cam_rig[1]) - conica::pose_translation(true_cam1_rig())).norm(), 2e-3);
}

// robust_fit on the rig: a threshold per camera, outliers of either camera found.
TEST_F(RigTest, RobustFitFindsOutliersOfEitherCamera) {
  RigViews noisy = make_rig_views(
      {rig_camera<EUCM<double>>(conica::identity_pose()), rig_camera<DoubleSphere<double>>(true_cam1_rig())},
      {checkerboard()}, 14, 91, 0.3);
  std::vector<std::size_t> moved;
  for (std::size_t k = 3; k < noisy.observations.size(); k += 29) {
    noisy.observations[k].uv += Eigen::Vector2d(18, -24);
    moved.push_back(k);
  }
  const Problem problem = rig_problem(
      noisy, {start_setup<EUCM<double>>(conica::identity_pose()), start_setup<DoubleSphere<double>>(true_cam1_rig())},
      95);
  conica::calib::RobustOptions options;
  options.solve.threads = 1;
  const auto fit = conica::calib::robust_fit(problem, options);
  ASSERT_EQ(fit.threshold_px.size(), 2u);
  for (double t : fit.threshold_px) {
    EXPECT_GT(t, 0.9);
    EXPECT_LT(t, 1.8);
  }
  int cameras_hit[2] = {0, 0};
  for (std::size_t k : moved) {
    EXPECT_EQ(fit.status[k], PointStatus::kOutlier) << k;
    ++cameras_hit[noisy.observations[k].camera];
  }
  EXPECT_GT(cameras_hit[0], 0);
  EXPECT_GT(cameras_hit[1], 0);
  const long flagged = std::count(fit.status.begin(), fit.status.end(), PointStatus::kOutlier);
  EXPECT_LT(flagged - static_cast<long>(moved.size()), static_cast<long>(0.01 * fit.status.size()));
}

// Two boards (9 x 6 of 25 mm and 7 x 5 of 30 mm) with independent poses in
// every frame, one camera; board 1 missing from frames 2 and 5 (its views
// unposed).
TEST(TwoTargets, ExactCornersFromAPerturbedStartGiveTheTruth) {
  RigViews views = make_rig_views({rig_camera<EUCM<double>>(conica::identity_pose())},
                                  {checkerboard(), checkerboard(7, 5, 0.03)}, 10, 101);
  drop_view(views, 2, 1);
  drop_view(views, 5, 1);
  const Problem problem = rig_problem(views, {start_setup<EUCM<double>>(conica::identity_pose())}, 102);
  ASSERT_EQ(problem.num_views(), 20);
  const Solution s = conica::calib::solve(problem, exact_options());
  ASSERT_TRUE(s.converged) << s.message;
  expect_intrinsics<EUCM<double>>(s.cameras[0], "camera 0");
  expect_views(s, views);
  EXPECT_FALSE(s.T_rig_target[problem.view_index(2, 1)].has_value());
  EXPECT_LT(rms(s), kExactRmsPx);
}

// Both at once: the rig of EUCM and KB4 with two boards per frame.
TEST(TwoTargets, OnARigOfTwoCameras) {
  const RigViews views = make_rig_views(
      {rig_camera<EUCM<double>>(conica::identity_pose()), rig_camera<KannalaBrandt4<double>>(true_cam1_rig())},
      {checkerboard(), checkerboard(7, 5, 0.03)}, 8, 111);
  std::mt19937 rng(112);
  std::normal_distribution<double> n(0.0, 1.0);
  const Problem problem = rig_problem(views,
                                      {start_setup<EUCM<double>>(conica::identity_pose()),
                                       start_setup<KannalaBrandt4<double>>(perturbed(true_cam1_rig(), rng, n))},
                                      113);
  const Solution s = conica::calib::solve(problem, exact_options());
  ASSERT_TRUE(s.converged) << s.message;
  expect_intrinsics<EUCM<double>>(s.cameras[0], "camera 0");
  expect_intrinsics<KannalaBrandt4<double>>(s.cameras[1], "camera 1");
  expect_pose(s.T_cam_rig[1], true_cam1_rig(), "T_cam1_rig");
  expect_views(s, views);
  EXPECT_LT(rms(s), kExactRmsPx);
}

}  // namespace
}  // namespace conica_calib_test
