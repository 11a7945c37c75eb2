// conica::calib::solve_calibration refuses bad input with a message that
// names the field and the problem.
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
using conica::calib::SolverOptions;

class SolveErrorsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cam_ = CameraFor<EUCM<double>>::get();
    views_ = make_views(EUCM<double>(to_params<EUCM<double>>(cam_.truth)), cam_.width, cam_.height, 3, 51);
    params_ = cam_.truth;
    options_.threads = 1;
  }
  /// Solving with the (edited) fixture's inputs throws invalid_argument
  /// whose message contains `expected`.
  void expect_refused(const std::string& expected, const std::string& model = "eucm") {
    try {
      conica::calib::solve_calibration(model, params_, views_.target, views_.observations, views_.poses, options_);
      ADD_FAILURE() << "no exception; expected one mentioning '" << expected << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }

  CalibCamera cam_;
  SyntheticViews views_;
  std::vector<double> params_;
  SolverOptions options_;
};

TEST_F(SolveErrorsTest, UnknownModel) { expect_refused("unknown camera model 'eucn'", "eucn"); }

TEST_F(SolveErrorsTest, WrongParameterCount) {
  params_.pop_back();
  expect_refused("eucm takes 6 parameters, got 5");
}

TEST_F(SolveErrorsTest, ParametersOutsideTheDomain) {
  params_[4] = 1.5;
  expect_refused("alpha");
  params_[4] = std::numeric_limits<double>::quiet_NaN();
  expect_refused("alpha is not a finite number");
}

TEST_F(SolveErrorsTest, UnknownFixedName) {
  options_.fixed = {"xi"};
  expect_refused("fixed: 'xi' is not a parameter of eucm");
}

TEST_F(SolveErrorsTest, FrameIndexOutOfRange) {
  views_.observations[7].frame = 3;
  expect_refused("frame_index[7] = 3 is outside [0, 3)");
}

TEST_F(SolveErrorsTest, PointIndexOutOfRange) {
  views_.observations[8].point = -1;
  expect_refused("point_index[8] = -1 is outside [0, 54)");
}

TEST_F(SolveErrorsTest, DuplicateObservation) {
  views_.observations[1].point = views_.observations[0].point;
  expect_refused("observes point 0 twice");
}

TEST_F(SolveErrorsTest, FrameWithoutObservations) {
  views_.poses.push_back(views_.poses.front());
  expect_refused("frame 3 has no observations");
}

TEST_F(SolveErrorsTest, SecondCameraIsNotSupportedYet) {
  views_.observations[0].camera = 1;
  expect_refused("only one camera");
}

TEST_F(SolveErrorsTest, NonFiniteCorner) {
  views_.observations[2].uv.x() = std::numeric_limits<double>::infinity();
  expect_refused("uv[2] is not finite");
}

TEST_F(SolveErrorsTest, CornerThatDoesNotProjectAtTheStart) {
  views_.poses[1].t_cam_board.z() = -1.0;  // board behind the camera
  expect_refused("54 observations do not project validly");
}

TEST_F(SolveErrorsTest, BadLossScale) {
  options_.loss = Loss::kCauchy;
  options_.loss_scale_px = 0.0;
  expect_refused("loss_scale_px must be a finite number > 0");
}

TEST(ParseLoss, NamesTheAcceptedValues) {
  EXPECT_EQ(conica::calib::parse_loss("cauchy"), Loss::kCauchy);
  EXPECT_THROW(conica::calib::parse_loss("l1"), std::invalid_argument);
}

}  // namespace
}  // namespace conica_calib_test
