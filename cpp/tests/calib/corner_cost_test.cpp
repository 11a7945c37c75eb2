// The per-corner cost of conica/calib/corner_cost.hpp, for every model: the
// residual's sign and value, its analytic Jacobians against automatic
// differentiation of an independent residual (Eigen's quaternion rotation and
// the model instantiated on ceres::Jet), and its refusals.
#include <gtest/gtest.h>

#include <ceres/autodiff_cost_function.h>

#include <Eigen/Geometry>

#include <memory>
#include <vector>

#include "calib_cameras.hpp"
#include "calib_test_support.hpp"
#include "conica/calib/corner_cost.hpp"
#include "synthetic_views.hpp"

namespace conica_calib_test {
namespace {

using conica::calib::CornerCost;
using conica::calib::kPoseBlockSize;
using conica::calib::PoseBlock;
using conica::calib::to_block;

// The brief's bound; both sides compute the same exact derivative, so the
// differences seen are ~1e-13 of the Jacobian's scale.
constexpr double kJacobianTolerance = 1e-8;
constexpr double kResidualTolerancePx = 1e-9;

/// r = f(R(q) X + t) - p with Eigen's rotation, on any scalar.
template <typename Camera>
struct IndependentResidual {
  Eigen::Vector3d X;
  Eigen::Vector2d observed;

  template <typename T>
  bool operator()(const T* params, const T* pose, T* r) const {
    using CameraT = WithScalar<Camera, T>;
    const CameraT camera{typename CameraT::Params(Eigen::Map<const typename CameraT::Params>(params))};
    const Eigen::Quaternion<T> q(pose[3], pose[0], pose[1], pose[2]);
    const conica::Vec3<T> Xc = q * X.cast<T>() + Eigen::Map<const conica::Vec3<T>>(pose + 4);
    conica::Vec2<T> uv;
    if (!camera.project(Xc, uv)) return false;
    r[0] = uv[0] - T(observed[0]);
    r[1] = uv[1] - T(observed[1]);
    return true;
  }
};

template <typename Camera>
class CornerCostTest : public ::testing::Test {
 protected:
  static constexpr int N = Camera::kNumParams;

  // Noisy corners of a few true views, and the pose blocks of a perturbed start.
  void SetUp() override {
    camera_ = CameraFor<Camera>::get();
    views_ = make_views(Camera(to_params<Camera>(camera_.truth)), camera_.width, camera_.height, 4, 5, 0.5);
    for (const auto& p : perturbed(views_.poses, 6)) poses_.push_back(to_block(p));
  }

  CalibCamera camera_;
  SyntheticViews views_;
  std::vector<PoseBlock> poses_;
};
TYPED_TEST_SUITE(CornerCostTest, ModelTypes, ModelName);

TYPED_TEST(CornerCostTest, ResidualIsProjectedMinusObserved) {
  using Camera = TypeParam;
  const Camera camera(to_params<Camera>(this->camera_.truth));
  for (const auto& o : this->views_.observations) {
    const conica::calib::Pose& pose = this->views_.poses[o.frame];
    const PoseBlock block = to_block(pose);
    Eigen::Vector2d uv, r;
    ASSERT_TRUE(camera.project(pose.q_cam_board * this->views_.target.points[o.point] + pose.t_cam_board, uv));
    const CornerCost<Camera> cost(this->views_.target.points[o.point], o.uv);
    const double* parameters[] = {this->camera_.truth.data(), block.data()};
    ASSERT_TRUE(cost.Evaluate(parameters, r.data(), nullptr));
    EXPECT_LT((r - (uv - o.uv)).norm(), kResidualTolerancePx);
  }
}

TYPED_TEST(CornerCostTest, JacobiansMatchAutomaticDifferentiation) {
  using Camera = TypeParam;
  constexpr int N = Camera::kNumParams;
  for (const std::vector<double>& params : {this->camera_.truth, this->camera_.start}) {
    for (const auto& o : this->views_.observations) {
      const Eigen::Vector3d& X = this->views_.target.points[o.point];
      const CornerCost<Camera> analytic(X, o.uv);
      const ceres::AutoDiffCostFunction<IndependentResidual<Camera>, 2, N, kPoseBlockSize> reference(
          new IndependentResidual<Camera>{X, o.uv});
      const double* parameters[] = {params.data(), this->poses_[o.frame].data()};
      Eigen::Vector2d r_a, r_j;
      Eigen::Matrix<double, 2, N, Eigen::RowMajor> dp_a, dp_j;
      Eigen::Matrix<double, 2, kPoseBlockSize, Eigen::RowMajor> dq_a, dq_j;
      double* jac_a[] = {dp_a.data(), dq_a.data()};
      double* jac_j[] = {dp_j.data(), dq_j.data()};
      ASSERT_TRUE(analytic.Evaluate(parameters, r_a.data(), jac_a));
      ASSERT_TRUE(reference.Evaluate(parameters, r_j.data(), jac_j));
      EXPECT_LT((r_a - r_j).norm(), kResidualTolerancePx);
      EXPECT_LE((dp_a - dp_j).cwiseAbs().maxCoeff(), kJacobianTolerance * dp_j.cwiseAbs().maxCoeff())
          << "d r / d params at frame " << o.frame << " point " << o.point;
      EXPECT_LE((dq_a - dq_j).cwiseAbs().maxCoeff(), kJacobianTolerance * dq_j.cwiseAbs().maxCoeff())
          << "d r / d pose at frame " << o.frame << " point " << o.point;
    }
  }
}

TYPED_TEST(CornerCostTest, ACornerBehindTheCameraFailsTheEvaluation) {
  using Camera = TypeParam;
  const CornerCost<Camera> cost(Eigen::Vector3d::Zero(), Eigen::Vector2d(600, 400));
  const PoseBlock behind = {0, 0, 0, 1, 0, 0, -1};  // X_cam = (0, 0, -1): invalid for every model here
  Eigen::Vector2d r(0, 0);
  Eigen::Matrix<double, 2, Camera::kNumParams, Eigen::RowMajor> dp;
  Eigen::Matrix<double, 2, kPoseBlockSize, Eigen::RowMajor> dq;
  double* jacobians[] = {dp.data(), dq.data()};
  const double* parameters[] = {this->camera_.truth.data(), behind.data()};
  EXPECT_FALSE(cost.Evaluate(parameters, r.data(), nullptr));
  EXPECT_FALSE(cost.Evaluate(parameters, r.data(), jacobians));
}

TYPED_TEST(CornerCostTest, IntrinsicsOutsideTheDomainFailTheEvaluation) {
  using Camera = TypeParam;
  const CornerCost<Camera> cost(Eigen::Vector3d::Zero(), Eigen::Vector2d(600, 400));
  const PoseBlock ahead = {0, 0, 0, 1, 0, 0, 1};
  std::vector<double> params = this->camera_.truth;
  params[0] = 0.0;  // fu = 0 is on the optimiser's bound but outside every model's domain
  Eigen::Vector2d r;
  const double* parameters[] = {params.data(), ahead.data()};
  EXPECT_FALSE(cost.Evaluate(parameters, r.data(), nullptr));
}

// The camera cache is keyed by values: changing the intrinsics in place (as
// Ceres does between iterations) must change the residual.
TYPED_TEST(CornerCostTest, ChangedIntrinsicsAreSeenThroughTheCache) {
  using Camera = TypeParam;
  const auto& o = this->views_.observations.front();
  const CornerCost<Camera> cost(this->views_.target.points[o.point], o.uv);
  std::vector<double> params = this->camera_.truth;
  const double* parameters[] = {params.data(), this->poses_[o.frame].data()};
  Eigen::Vector2d before, after;
  ASSERT_TRUE(cost.Evaluate(parameters, before.data(), nullptr));
  params[2] += 3.0;  // u0: the residual's x moves by exactly 3 px
  ASSERT_TRUE(cost.Evaluate(parameters, after.data(), nullptr));
  EXPECT_NEAR(after[0] - before[0], 3.0, kResidualTolerancePx);
  EXPECT_NEAR(after[1], before[1], kResidualTolerancePx);
}

}  // namespace
}  // namespace conica_calib_test
