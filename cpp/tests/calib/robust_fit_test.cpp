// conica::calib::robust_fit through the public API, for every model: gross
// outliers among noisy corners are found and the truth is recovered; a view
// whose corners are mislabelled is rejected; too few surviving views fail the
// calibration.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "calib_cameras.hpp"
#include "calib_test_support.hpp"
#include "conica/calib/solve.hpp"
#include "synthetic_views.hpp"

namespace conica_calib_test {
namespace {

using conica::calib::CalibrationFailure;
using conica::calib::PointStatus;
using conica::calib::Problem;
using conica::calib::RobustFit;
using conica::calib::RobustOptions;

constexpr int kFrames = 20;
constexpr double kOutlierFraction = 0.05, kMinOutlierPx = 20.0, kMaxOutlierPx = 50.0;

/// Moves a seeded `fraction` of the corners (outside frame `spare`) by
/// 20-50 px in a random direction; returns which.
std::vector<bool> add_outliers(SyntheticViews& views, double fraction, unsigned seed, int spare = -1) {
  constexpr double kPi = 3.14159265358979323846;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < views.observations.size(); ++k) {
    if (views.observations[k].frame != spare) order.push_back(k);
  }
  std::shuffle(order.begin(), order.end(), rng);
  const auto n = static_cast<std::size_t>(std::lround(fraction * static_cast<double>(order.size())));
  std::vector<bool> outlier(views.observations.size(), false);
  for (std::size_t i = 0; i < n; ++i) {
    const double angle = 2 * kPi * unit(rng), length = kMinOutlierPx + (kMaxOutlierPx - kMinOutlierPx) * unit(rng);
    views.observations[order[i]].uv += length * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    outlier[order[i]] = true;
  }
  return outlier;
}

/// The corner ids of one frame shuffled (seeded): a wrong labelling that, unlike
/// reversed ids (the board turned by 180 degrees), no pose of the board explains.
void mislabel(SyntheticViews& views, int frame, unsigned seed) {
  std::vector<int> ids;
  for (const auto& o : views.observations) {
    if (o.frame == frame) ids.push_back(o.point);
  }
  std::mt19937 rng(seed);
  std::shuffle(ids.begin(), ids.end(), rng);
  std::size_t i = 0;
  for (auto& o : views.observations) {
    if (o.frame == frame) o.point = ids[i++];
  }
}

RobustOptions robust_options() {
  RobustOptions options;
  options.solve.threads = 1;
  return options;
}

template <typename Camera>
class RobustFitTest : public ::testing::Test {};
TYPED_TEST_SUITE(RobustFitTest, ModelTypes, ModelName);

// 0.3 px noise, 5 % of the corners 20-50 px off, and frame 5 mislabelled:
// the fit finds >= 95 % of the outliers and flags < 1 % of the good corners,
// rejects frame 5 and no other, and every free parameter ends within 3 of
// its reported standard deviations of the truth.
TYPED_TEST(RobustFitTest, NoisyCornersWithOutliersAndAMislabelledView) {
  using Camera = TypeParam;
  constexpr double kNoisePx = 0.3, kMaxZ = 3.0;
  constexpr int kBadFrame = 5;
  const CalibCamera cam = CameraFor<Camera>::get();
  SyntheticViews views = make_views(typed_camera<Camera>(cam.truth), cam.width, cam.height, kFrames, 61, kNoisePx);
  const std::vector<bool> outlier = add_outliers(views, kOutlierFraction, 62, kBadFrame);
  mislabel(views, kBadFrame, 63);
  const Problem problem =
      single_camera_problem(typed_camera<Camera>(cam.start), cam.fixed, views, perturbed(views.poses, 64));
  const RobustFit fit = conica::calib::robust_fit(problem, robust_options());

  ASSERT_TRUE(fit.solution.converged) << fit.solution.message;
  ASSERT_EQ(fit.status.size(), views.observations.size());
  ASSERT_EQ(fit.view_rejected.size(), static_cast<std::size_t>(kFrames));
  for (int v = 0; v < kFrames; ++v) {
    if (v == kBadFrame) {
      EXPECT_NE(fit.view_rejected[v].find("pose fit failed"), std::string::npos) << fit.view_rejected[v];
      EXPECT_FALSE(fit.solution.T_rig_target[v].has_value());
    } else {
      EXPECT_EQ(fit.view_rejected[v], "") << "view " << v;
    }
  }
  int outliers = 0, found = 0, good = 0, flagged = 0;
  for (std::size_t k = 0; k < views.observations.size(); ++k) {
    if (views.observations[k].frame == kBadFrame) {
      EXPECT_EQ(fit.status[k], PointStatus::kViewRejected) << k;
    } else if (outlier[k]) {
      ++outliers;
      found += fit.status[k] == PointStatus::kOutlier;
    } else {
      ++good;
      flagged += fit.status[k] != PointStatus::kInlier;
    }
  }
  ASSERT_GT(outliers, 0);
  EXPECT_GE(found, 0.95 * outliers) << found << " of " << outliers << " outliers found";
  EXPECT_LT(flagged, 0.01 * good) << flagged << " of " << good << " good corners flagged";
  ASSERT_EQ(fit.threshold_px.size(), 1u);
  EXPECT_GT(fit.threshold_px[0], 3.0 * kNoisePx);  // ~4 sigma of 0.3 px noise
  EXPECT_LT(fit.threshold_px[0], 6.0 * kNoisePx);

  ASSERT_TRUE(fit.solution.covariance[0].matrix.has_value()) << fit.solution.covariance[0].message;
  const Eigen::MatrixXd& cov = *fit.solution.covariance[0].matrix;
  const std::vector<double> params = params_of(fit.solution.cameras[0]);
  for (int i = 0; i < Camera::kNumParams; ++i) {
    const double sd = std::sqrt(cov(i, i));
    if (sd == 0.0) continue;  // fixed
    EXPECT_LT(std::abs(params[i] - cam.truth[i]) / sd, kMaxZ)
        << Camera::kParamNames[i] << " = " << params[i] << " +- " << sd << ", truth " << cam.truth[i];
  }
}

// Exact corners with 5 % outliers: every outlier found, no good corner
// flagged, and the last (non-robust) solve on the inliers gives the truth.
TYPED_TEST(RobustFitTest, ExactCornersWithOutliersGiveTheTruth) {
  using Camera = TypeParam;
  // Parameters: relative, and absolute for a zero truth (
  // eucm_spline's control values, in pixels).
  constexpr double kParamRelTolerance = 1e-6;
  const CalibCamera cam = CameraFor<Camera>::get();
  SyntheticViews views = make_views(typed_camera<Camera>(cam.truth), cam.width, cam.height, kFrames, 71);
  const std::vector<bool> outlier = add_outliers(views, kOutlierFraction, 72);
  const Problem problem =
      single_camera_problem(typed_camera<Camera>(cam.start), cam.fixed, views, perturbed(views.poses, 73));
  const RobustFit fit = conica::calib::robust_fit(problem, robust_options());
  ASSERT_TRUE(fit.solution.converged) << fit.solution.message;
  for (std::size_t k = 0; k < views.observations.size(); ++k) {
    EXPECT_EQ(fit.status[k], outlier[k] ? PointStatus::kOutlier : PointStatus::kInlier) << k;
  }
  expect_params_near<Camera>(fit.solution.cameras[0], cam.truth, kParamRelTolerance);
  EXPECT_EQ(fit.threshold_px[0], robust_options().min_outlier_px);  // no noise: the floor
}

class RobustFitViewsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cam_ = CameraFor<conica::EUCM<double>>::get();
    views_ = make_views(typed_camera<conica::EUCM<double>>(cam_.truth), cam_.width, cam_.height, 4, 81, 0.3);
  }
  Problem problem() const {
    return single_camera_problem(typed_camera<conica::EUCM<double>>(cam_.start), {}, views_,
                                 perturbed(views_.poses, 82));
  }
  CalibCamera cam_;
  SyntheticViews views_;
};

TEST_F(RobustFitViewsTest, FourGoodViewsAreEnough) {
  const RobustFit fit = conica::calib::robust_fit(problem(), robust_options());
  EXPECT_TRUE(fit.solution.converged) << fit.solution.message;
  EXPECT_EQ(std::count(fit.status.begin(), fit.status.end(), PointStatus::kViewRejected), 0);
}

TEST_F(RobustFitViewsTest, FewerThanThreeSurvivingViewsFailTheCalibration) {
  mislabel(views_, 1, 83);
  mislabel(views_, 2, 84);
  try {
    conica::calib::robust_fit(problem(), robust_options());
    ADD_FAILURE() << "no CalibrationFailure";
  } catch (const CalibrationFailure& e) {
    EXPECT_NE(std::string(e.what()).find("only 2 of 4 views could be fitted; a calibration needs at least 3"),
              std::string::npos)
        << e.what();
  }
  // With min_views = 2 the same data calibrate, without the two bad views.
  RobustOptions options = robust_options();
  options.min_views = 2;
  const RobustFit fit = conica::calib::robust_fit(problem(), options);
  EXPECT_NE(fit.view_rejected[1].find("pose fit failed"), std::string::npos);
  EXPECT_NE(fit.view_rejected[2].find("pose fit failed"), std::string::npos);
  EXPECT_EQ(fit.view_rejected[0], "");
  EXPECT_EQ(fit.view_rejected[3], "");
}

// Reversed ids are the board turned by 180 degrees about its normal (the 9 x 6
// grid is symmetric): from a start near the true pose no local fit reaches
// the turned one, and the view is rejected; from the turned pose it fits, and
// rightly so, as nothing in the corners tells the two apart.
TEST_F(RobustFitViewsTest, ReversedIdsAreRejectedFromTheTruePoseButFitFromTheTurnedOne) {
  constexpr double kPi = 3.14159265358979323846;
  views_ = make_views(typed_camera<conica::EUCM<double>>(cam_.truth), cam_.width, cam_.height, 6, 85, 0.3);
  for (auto& o : views_.observations) {
    if (o.frame == 2) o.point = kBoardCols * kBoardRows - 1 - o.point;
  }
  Problem p = problem();
  const RobustFit rejected = conica::calib::robust_fit(p, robust_options());
  EXPECT_NE(rejected.view_rejected[2].find("pose fit failed"), std::string::npos) << rejected.view_rejected[2];
  const Pose turn = conica::make_pose(Eigen::Quaterniond(Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ())),
                                      Eigen::Vector3d((kBoardCols - 1) * kSquare, (kBoardRows - 1) * kSquare, 0));
  p.T_rig_target[2] = conica::compose(*p.T_rig_target[2], turn);
  const RobustFit fitted = conica::calib::robust_fit(p, robust_options());
  EXPECT_EQ(fitted.view_rejected[2], "");
  for (std::size_t k = 0; k < fitted.status.size(); ++k) {
    if (views_.observations[k].frame == 2) {
      EXPECT_NE(fitted.status[k], PointStatus::kViewRejected) << k;
    }
  }
  EXPECT_LE(std::count(fitted.status.begin(), fitted.status.end(), PointStatus::kOutlier),
            static_cast<long>(0.01 * fitted.status.size()));
}

// Views without a pose take no part (their corners are kViewRejected): two
// posed views are too few before any solve.
TEST_F(RobustFitViewsTest, FewerThanThreePosedViewsFailTheCalibration) {
  Problem p = problem();
  p.T_rig_target[0].reset();
  p.T_rig_target[3].reset();
  try {
    conica::calib::robust_fit(p, robust_options());
    ADD_FAILURE() << "no CalibrationFailure";
  } catch (const CalibrationFailure& e) {
    EXPECT_NE(std::string(e.what()).find("only 2 of 2 views could be fitted"), std::string::npos) << e.what();
  }
  RobustOptions options = robust_options();
  options.min_views = 2;
  const RobustFit fit = conica::calib::robust_fit(p, options);
  for (std::size_t k = 0; k < p.observations.size(); ++k) {
    const int f = p.observations[k].frame;
    EXPECT_EQ(fit.status[k] == PointStatus::kViewRejected, f == 0 || f == 3) << k;
  }
  EXPECT_EQ(fit.view_rejected[0], "");  // never posed: not "rejected"
}

// The starting classification is only a start: good corners marked as
// outliers come back as inliers, a wrong one marked as an inlier goes.
TEST_F(RobustFitViewsTest, TheInitialClassificationIsRevised) {
  views_.observations[10].uv += Eigen::Vector2d(25, 0);
  std::vector<bool> inliers(views_.observations.size(), true);
  for (std::size_t k = 60; k < 70; ++k) inliers[k] = false;
  const RobustFit fit = conica::calib::robust_fit(problem(), robust_options(), inliers);
  EXPECT_EQ(fit.status[10], PointStatus::kOutlier);
  for (std::size_t k = 60; k < 70; ++k) EXPECT_EQ(fit.status[k], PointStatus::kInlier) << k;
  EXPECT_GE(fit.rounds, 2);
}

}  // namespace
}  // namespace conica_calib_test
