// The pose block of conica/calib/pose.hpp: the transform against Eigen's
// rotation, its Jacobian against ceres::Jet and, on the manifold, against
// central differences of Eigen's rotation.
#include <gtest/gtest.h>

#include <ceres/jet.h>
#include <ceres/manifold.h>

#include <random>

#include "conica/calib/pose.hpp"

namespace {

using conica::calib::from_block;
using conica::calib::kPoseBlockSize;
using conica::calib::Pose;
using conica::calib::PoseBlock;
using conica::calib::to_block;
using conica::calib::transform_point;
using Jacobian = Eigen::Matrix<double, 3, kPoseBlockSize, Eigen::RowMajor>;

// Rounding of a few products of unit-scale numbers.
constexpr double kTolerance = 1e-12;
// Central differences with step h: truncation ~h^2, rounding ~eps/h.
constexpr double kStep = 1e-6, kNumericTolerance = 1e-8;

struct Case {
  Pose pose;
  Eigen::Vector3d X;
};

std::vector<Case> cases() {
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Case> out;
  for (int k = 0; k < 20; ++k) {
    Case c;
    c.pose.q_cam_board = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
    c.pose.t_cam_board = Eigen::Vector3d(n(rng), n(rng), n(rng));
    c.X = Eigen::Vector3d(n(rng), n(rng), n(rng));
    out.push_back(c);
  }
  return out;
}

TEST(Pose, BlockRoundTripKeepsTheRotationAndNormalises) {
  Pose p;
  p.q_cam_board = Eigen::Quaterniond(2.0, -0.4, 0.6, 1.0);  // not unit: the block holds the unit one
  p.t_cam_board = Eigen::Vector3d(0.1, -0.2, 0.3);
  const PoseBlock b = to_block(p);
  EXPECT_NEAR(Eigen::Map<const Eigen::Vector4d>(b.data()).norm(), 1.0, kTolerance);
  EXPECT_NEAR(b[3], 2.0 / p.q_cam_board.norm(), kTolerance);  // w last, Eigen's storage order
  const Pose back = from_block(b);
  EXPECT_LT(back.q_cam_board.angularDistance(p.q_cam_board.normalized()), kTolerance);
  EXPECT_EQ(back.t_cam_board, p.t_cam_board);
}

TEST(Pose, TransformMatchesEigenRotation) {
  for (const Case& c : cases()) {
    const PoseBlock b = to_block(c.pose);
    const Eigen::Vector3d expected = c.pose.q_cam_board.toRotationMatrix() * c.X + c.pose.t_cam_board;
    EXPECT_LT((transform_point(b.data(), c.X) - expected).norm(), kTolerance * (1 + expected.norm()));
  }
}

TEST(Pose, AmbientJacobianMatchesJet) {
  using Jet = ceres::Jet<double, kPoseBlockSize>;
  for (const Case& c : cases()) {
    const PoseBlock b = to_block(c.pose);
    Jacobian analytic;
    transform_point(b.data(), c.X, &analytic);
    Jet block[kPoseBlockSize];
    for (int i = 0; i < kPoseBlockSize; ++i) block[i] = Jet(b[i], i);
    const conica::Vec3<Jet> Xc = transform_point(block, conica::Vec3<Jet>(c.X.cast<Jet>()));
    for (int r = 0; r < 3; ++r) {
      for (int i = 0; i < kPoseBlockSize; ++i) EXPECT_NEAR(analytic(r, i), Xc[r].v[i], kTolerance * (1 + c.X.norm()));
    }
  }
}

// On the manifold (what the solver sees): J * PlusJacobian against central
// differences of X -> R(Plus(q, delta)) X + t computed with Eigen's rotation.
TEST(Pose, TangentJacobianMatchesCentralDifferencesOfEigenRotation) {
  const ceres::EigenQuaternionManifold manifold;
  for (const Case& c : cases()) {
    const PoseBlock b = to_block(c.pose);
    Jacobian ambient;
    transform_point(b.data(), c.X, &ambient);
    Eigen::Matrix<double, 4, 3, Eigen::RowMajor> plus_jacobian;
    manifold.PlusJacobian(b.data(), plus_jacobian.data());
    const Eigen::Matrix3d analytic = ambient.leftCols<4>() * plus_jacobian;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d rotated[2];
      for (int s = 0; s < 2; ++s) {
        Eigen::Vector3d delta = Eigen::Vector3d::Zero();
        delta[k] = s == 0 ? kStep : -kStep;
        Eigen::Quaterniond q;
        manifold.Plus(b.data(), delta.data(), q.coeffs().data());
        rotated[s] = q.toRotationMatrix() * c.X;
      }
      const Eigen::Vector3d numeric = (rotated[0] - rotated[1]) / (2 * kStep);
      EXPECT_LT((analytic.col(k) - numeric).norm(), kNumericTolerance * (1 + c.X.norm()));
    }
    EXPECT_EQ(Eigen::Matrix3d(ambient.rightCols<3>()), Eigen::Matrix3d::Identity());
  }
}

}  // namespace
