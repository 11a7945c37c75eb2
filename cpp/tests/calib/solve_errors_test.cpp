// conica::calib::solve (and robust_fit, which checks the same problem)
// refuses bad input with std::invalid_argument whose message names the field
// and the problem.
#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

#include "calib_cameras.hpp"
#include "calib_test_support.hpp"
#include "conica/calib/solve.hpp"
#include "synthetic_views.hpp"

namespace conica_calib_test {
namespace {

using conica::EUCM;
using conica::calib::Loss;
using conica::calib::Problem;
using conica::calib::SolveOptions;

class SolveErrorsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cam_ = CameraFor<EUCM<double>>::get();
    views_ = make_views(typed_camera<EUCM<double>>(cam_.truth), cam_.width, cam_.height, 3, 51);
    problem_ = single_camera_problem(typed_camera<EUCM<double>>(cam_.truth), {}, views_, views_.poses);
    options_.threads = 1;
  }
  /// Solving the (edited) fixture's problem throws invalid_argument whose
  /// message contains `expected`.
  void expect_refused(const std::string& expected) {
    try {
      conica::calib::solve(problem_, options_, use_);
      ADD_FAILURE() << "no exception; expected one mentioning '" << expected << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
  void set_params(const std::vector<double>& p) { problem_.cameras[0].camera = typed_camera<EUCM<double>>(p); }

  CalibCamera cam_;
  SyntheticViews views_;
  Problem problem_;
  SolveOptions options_;
  std::vector<bool> use_;
};

TEST_F(SolveErrorsTest, TheFixtureIsAccepted) {
  const auto s = conica::calib::solve(problem_, options_);
  EXPECT_TRUE(s.converged) << s.message;
}

TEST_F(SolveErrorsTest, ParametersOutsideTheBounds) {
  std::vector<double> p = cam_.truth;
  p[4] = 1.5;
  set_params(p);
  expect_refused("cameras[0] (eucm): initial alpha = 1.5 is outside its bounds [0, 1]");
  p[4] = std::numeric_limits<double>::quiet_NaN();
  set_params(p);
  expect_refused("alpha");
}

// Inside the optimiser's bounds but outside the model's domain (fu = 0 is
// EUCM's lower bound; NaN is no number): refused by name, before Ceres would
// fail its first evaluation.
TEST_F(SolveErrorsTest, ParametersOutsideTheDomain) {
  std::vector<double> p = cam_.truth;
  p[0] = 0.0;
  set_params(p);
  expect_refused("cameras[0] (eucm): fu must be > 0");
  p = cam_.truth;
  p[4] = std::numeric_limits<double>::quiet_NaN();
  set_params(p);
  expect_refused("cameras[0] (eucm): alpha is not a finite number");
}

// Double sphere's xi = -1 is on its bound [-1, 1] but outside its domain (-1, 1].
TEST(SolveDomain, DoubleSphereXiOnItsBoundIsRefused) {
  using conica::DoubleSphere;
  const CalibCamera cam = CameraFor<DoubleSphere<double>>::get();
  const SyntheticViews views = make_views(typed_camera<DoubleSphere<double>>(cam.truth), cam.width, cam.height, 3, 52);
  std::vector<double> start = cam.truth;
  start[4] = -1.0;
  SolveOptions options;
  options.threads = 1;
  try {
    const auto s = conica::calib::solve(
        single_camera_problem(typed_camera<DoubleSphere<double>>(start), {}, views, views.poses), options);
    ADD_FAILURE() << "no exception; the solve said: " << s.message;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cameras[0] (ds): xi = -1 must be in (-1, 1]"), std::string::npos) << e.what();
  }
}

TEST_F(SolveErrorsTest, UnknownFixedName) {
  problem_.cameras[0].fixed = {"xi"};
  expect_refused("fixed: 'xi' is not a parameter of eucm (parameters: fu fv u0 v0 alpha beta)");
}

TEST_F(SolveErrorsTest, NoCameraNoTargetNoFrame) {
  Problem p = problem_;
  problem_.cameras.clear();
  expect_refused("cameras: at least one camera is needed");
  problem_ = p;
  problem_.targets.clear();
  expect_refused("targets: at least one target is needed");
  problem_ = p;
  problem_.num_frames = 0;
  expect_refused("num_frames: at least one frame is needed");
}

TEST_F(SolveErrorsTest, CameraZeroMustBeTheRigFrame) {
  problem_.cameras[0].T_cam_rig[4] = 0.01;
  expect_refused("cameras[0].T_cam_rig must be the identity: camera 0 defines the rig frame");
}

TEST_F(SolveErrorsTest, NonFiniteOrZeroPoses) {
  problem_.T_rig_target[1]->coeffRef(5) = std::numeric_limits<double>::infinity();
  expect_refused("T_rig_target[1] is not finite");
  SetUp();
  problem_.T_rig_target[2]->head<4>().setZero();
  expect_refused("T_rig_target[2]: the quaternion is zero");
  SetUp();
  problem_.cameras.push_back(problem_.cameras[0]);
  problem_.cameras[1].T_cam_rig[0] = std::numeric_limits<double>::quiet_NaN();
  expect_refused("cameras[1].T_cam_rig is not finite");
}

TEST_F(SolveErrorsTest, OnePosePerView) {
  problem_.T_rig_target.pop_back();
  expect_refused("T_rig_target: 2 poses for 3 views (one per frame and target)");
}

TEST_F(SolveErrorsTest, NonFiniteTargetPoint) {
  problem_.targets[0].points[4].y() = std::numeric_limits<double>::quiet_NaN();
  expect_refused("targets[0].points[4] is not finite");
}

TEST_F(SolveErrorsTest, CameraIndexOutOfRange) {
  problem_.observations[6].camera = 1;
  expect_refused("observation 6: camera 1 is outside [0, 1) (one per camera)");
}

TEST_F(SolveErrorsTest, FrameIndexOutOfRange) {
  problem_.observations[7].frame = 3;
  expect_refused("observation 7: frame 3 is outside [0, 3) (one per frame)");
}

TEST_F(SolveErrorsTest, TargetIndexOutOfRange) {
  problem_.observations[9].target = 1;
  expect_refused("observation 9: target 1 is outside [0, 1) (one per target)");
  problem_.observations[9].target = -1;
  expect_refused("observation 9: target -1 is outside [0, 1)");
}

TEST_F(SolveErrorsTest, PointIndexOutOfRange) {
  problem_.observations[8].point = -1;
  expect_refused("observation 8: point -1 is outside [0, 54) (one per target point)");
}

TEST_F(SolveErrorsTest, DuplicateObservation) {
  problem_.observations[1].point = problem_.observations[0].point;
  expect_refused("observation 1: camera 0 sees point 0 of target 0 twice in frame 0");
}

// (camera, frame, target, point) is the key: the same point in the same frame
// by another camera is not a duplicate.
TEST_F(SolveErrorsTest, TheSamePointSeenByTwoCamerasIsNotADuplicate) {
  problem_.cameras.push_back(problem_.cameras[0]);
  const std::size_t n = problem_.observations.size();
  for (std::size_t k = 0; k < n; ++k) {
    conica::calib::Observation o = problem_.observations[k];
    o.camera = 1;
    problem_.observations.push_back(o);
  }
  const auto s = conica::calib::solve(problem_, options_);
  EXPECT_TRUE(s.converged) << s.message;
  // ... but twice by camera 1 is.
  problem_.observations.push_back(problem_.observations[n + 5]);
  expect_refused("observation " + std::to_string(2 * n) + ": camera 1 sees point 5 of target 0 twice in frame 0");
}

TEST_F(SolveErrorsTest, UseMaskSize) {
  use_.assign(problem_.observations.size() - 1, true);
  expect_refused("use: " + std::to_string(problem_.observations.size() - 1) + " flags for " +
                 std::to_string(problem_.observations.size()) + " observations");
}

TEST_F(SolveErrorsTest, UsedObservationOfAViewWithoutPose) {
  problem_.T_rig_target[1].reset();
  const int first = 54;  // frame 1's first observation
  ASSERT_EQ(problem_.observations[first].frame, 1);
  expect_refused("observation " + std::to_string(first) + " is used, but its view (frame 1, target 0) has no pose");
  // Not used: accepted, and the view stays without a pose.
  use_.assign(problem_.observations.size(), true);
  for (std::size_t k = 0; k < use_.size(); ++k) use_[k] = problem_.observations[k].frame != 1;
  const auto s = conica::calib::solve(problem_, options_, use_);
  EXPECT_TRUE(s.converged) << s.message;
  EXPECT_FALSE(s.T_rig_target[1].has_value());
  EXPECT_FALSE(s.residuals[first].allFinite());
}

TEST_F(SolveErrorsTest, NonFiniteCorner) {
  problem_.observations[2].uv.x() = std::numeric_limits<double>::infinity();
  expect_refused("observation 2: the pixel is not finite");
}

TEST_F(SolveErrorsTest, CornerThatDoesNotProjectAtTheStart) {
  problem_.T_rig_target[1]->coeffRef(6) = -1.0;  // board behind the camera
  expect_refused(
      "54 observations do not project validly from the initial intrinsics and poses (the first: camera 0, "
      "frame 1, target 0, point 0)");
}

TEST_F(SolveErrorsTest, BadLossScale) {
  options_.loss = Loss::kCauchy;
  options_.loss_scale_px = 0.0;
  expect_refused("loss_scale_px must be a finite number > 0");
}

TEST_F(SolveErrorsTest, BadIterationsOrThreads) {
  options_.max_iterations = -1;
  expect_refused("max_iterations must be >= 0, got -1");
  options_.max_iterations = 10;
  options_.threads = 0;
  expect_refused("threads must be >= 1, got 0");
}

TEST_F(SolveErrorsTest, RobustFitChecksItsInlierMask) {
  conica::calib::RobustOptions options;
  options.solve = options_;
  EXPECT_THROW(conica::calib::robust_fit(problem_, options, std::vector<bool>(3, true)), std::invalid_argument);
  problem_.observations[7].frame = 3;
  try {
    conica::calib::robust_fit(problem_, options);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("observation 7: frame 3 is outside [0, 3)"), std::string::npos) << e.what();
  }
}

// robust_fit indexes its per-view tables by frame * targets + target: an
// observation out of range must be refused before that, not read out of bounds.
TEST_F(SolveErrorsTest, RobustFitRefusesAnOutOfRangeFrameBeforeIndexingByIt) {
  conica::calib::RobustOptions options;
  options.solve = options_;
  problem_.observations[7].frame = std::numeric_limits<int>::max();
  try {
    conica::calib::robust_fit(problem_, options);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("observation 7: frame 2147483647 is outside [0, 3)"), std::string::npos)
        << e.what();
  }
}

TEST(ParseLoss, NamesTheAcceptedValues) {
  EXPECT_EQ(conica::calib::parse_loss("none"), Loss::kNone);
  EXPECT_EQ(conica::calib::parse_loss("huber"), Loss::kHuber);
  EXPECT_EQ(conica::calib::parse_loss("cauchy"), Loss::kCauchy);
  try {
    conica::calib::parse_loss("l1");
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("loss must be 'none', 'huber' or 'cauchy', got 'l1'"), std::string::npos);
  }
}

}  // namespace
}  // namespace conica_calib_test
