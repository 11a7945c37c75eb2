// The pose layout of conica/transforms.hpp (qw qx qy qz tx ty tz): make_pose
// and its accessors, transform_point against Eigen's rotation, its 3 x 7
// Jacobian against ceres::Jet and, on the manifold (Ceres' QuaternionManifold,
// w first), against central differences of Eigen's rotation; compose and
// inverse against Eigen::Isometry3d.
#include "conica/transforms.hpp"

#include <ceres/jet.h>
#include <ceres/manifold.h>
#include <ceres/product_manifold.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>
#include <vector>

namespace {

using conica::compose;
using conica::identity_pose;
using conica::inverse;
using conica::kPoseSize;
using conica::make_pose;
using conica::Pose;
using conica::pose_rotation;
using conica::pose_translation;
using conica::transform_point;
using Jacobian = Eigen::Matrix<double, 3, kPoseSize, Eigen::RowMajor>;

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
    const Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
    const Eigen::Vector3d t(n(rng), n(rng), n(rng));
    c.pose = make_pose(q, t);
    c.X = Eigen::Vector3d(n(rng), n(rng), n(rng));
    out.push_back(c);
  }
  return out;
}

Eigen::Isometry3d isometry(const Pose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = pose_rotation(p).toRotationMatrix();
  T.translation() = pose_translation(p);
  return T;
}

TEST(Transforms, MakePoseNormalisesAndStoresWFirst) {
  const Eigen::Quaterniond q(2.0, -0.4, 0.6, 1.0);  // not unit: the pose holds the unit one
  const Eigen::Vector3d t(0.1, -0.2, 0.3);
  const Pose p = make_pose(q, t);
  EXPECT_NEAR(p.head<4>().norm(), 1.0, kTolerance);
  EXPECT_NEAR(p[0], 2.0 / q.norm(), kTolerance);  // w first, Ceres' QuaternionManifold order
  EXPECT_NEAR(p[1], -0.4 / q.norm(), kTolerance);
  EXPECT_NEAR(p[3], 1.0 / q.norm(), kTolerance);
  EXPECT_LT(pose_rotation(p).angularDistance(q.normalized()), kTolerance);
  EXPECT_EQ(pose_translation(p), t);
  EXPECT_EQ(Eigen::Vector3d(p.tail<3>()), t);
  Pose expected_identity;
  expected_identity << 1, 0, 0, 0, 0, 0, 0;
  EXPECT_EQ(identity_pose(), expected_identity);
}

TEST(Transforms, TransformMatchesEigenRotation) {
  for (const Case& c : cases()) {
    const Eigen::Vector3d expected = pose_rotation(c.pose).toRotationMatrix() * c.X + pose_translation(c.pose);
    EXPECT_LT((transform_point(c.pose.data(), c.X) - expected).norm(), kTolerance * (1 + expected.norm()));
    EXPECT_LT((transform_point(c.pose, c.X) - expected).norm(), kTolerance * (1 + expected.norm()));
    EXPECT_LT((transform_point(c.pose, c.X) - isometry(c.pose) * c.X).norm(), kTolerance * (1 + expected.norm()));
  }
}

TEST(Transforms, AmbientJacobianMatchesJet) {
  using Jet = ceres::Jet<double, kPoseSize>;
  for (const Case& c : cases()) {
    Jacobian analytic;
    transform_point(c.pose.data(), c.X, &analytic);
    Jet block[kPoseSize];
    for (int i = 0; i < kPoseSize; ++i) block[i] = Jet(c.pose[i], i);
    const conica::Vec3<Jet> Xa = transform_point(block, conica::Vec3<Jet>(c.X.cast<Jet>()));
    for (int r = 0; r < 3; ++r) {
      EXPECT_NEAR(Xa[r].a, transform_point(c.pose, c.X)[r], kTolerance * (1 + c.X.norm()));
      for (int i = 0; i < kPoseSize; ++i) EXPECT_NEAR(analytic(r, i), Xa[r].v[i], kTolerance * (1 + c.X.norm()));
    }
  }
}

// Off the unit sphere too (the formula's smooth extension, which Ceres may
// evaluate before a step is normalised): Jet and analytic agree.
TEST(Transforms, AmbientJacobianMatchesJetOffTheUnitSphere) {
  using Jet = ceres::Jet<double, kPoseSize>;
  for (const Case& c : cases()) {
    Pose p = c.pose;
    p.head<4>() *= 1.3;
    Jacobian analytic;
    transform_point(p.data(), c.X, &analytic);
    Jet block[kPoseSize];
    for (int i = 0; i < kPoseSize; ++i) block[i] = Jet(p[i], i);
    const conica::Vec3<Jet> Xa = transform_point(block, conica::Vec3<Jet>(c.X.cast<Jet>()));
    for (int r = 0; r < 3; ++r) {
      for (int i = 0; i < kPoseSize; ++i) EXPECT_NEAR(analytic(r, i), Xa[r].v[i], kTolerance * (1 + c.X.norm()));
    }
  }
}

/// Eigen's quaternion of a w-first block.
Eigen::Quaterniond from_w_first(const double* q) { return Eigen::Quaterniond(q[0], q[1], q[2], q[3]); }

// On the manifold (what the solver sees): J * PlusJacobian against central
// differences of delta -> R(Plus(q, delta)) X + t with Eigen's rotation.
TEST(Transforms, TangentJacobianMatchesCentralDifferencesOfEigenRotation) {
  const ceres::QuaternionManifold manifold;
  for (const Case& c : cases()) {
    Jacobian ambient;
    transform_point(c.pose.data(), c.X, &ambient);
    Eigen::Matrix<double, 4, 3, Eigen::RowMajor> plus_jacobian;
    manifold.PlusJacobian(c.pose.data(), plus_jacobian.data());
    const Eigen::Matrix3d analytic = ambient.leftCols<4>() * plus_jacobian;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d rotated[2];
      for (int s = 0; s < 2; ++s) {
        Eigen::Vector3d delta = Eigen::Vector3d::Zero();
        delta[k] = s == 0 ? kStep : -kStep;
        double q[4];
        manifold.Plus(c.pose.data(), delta.data(), q);
        rotated[s] = from_w_first(q).toRotationMatrix() * c.X;
      }
      const Eigen::Vector3d numeric = (rotated[0] - rotated[1]) / (2 * kStep);
      EXPECT_LT((analytic.col(k) - numeric).norm(), kNumericTolerance * (1 + c.X.norm()));
    }
    EXPECT_EQ(Eigen::Matrix3d(ambient.rightCols<3>()), Eigen::Matrix3d::Identity());
  }
}

// The whole 7-block on the solver's pose manifold (QuaternionManifold x
// EuclideanManifold<3>): 6 tangent directions against central differences.
TEST(Transforms, PoseManifoldJacobianMatchesCentralDifferences) {
  const ceres::ProductManifold<ceres::QuaternionManifold, ceres::EuclideanManifold<3>> manifold;
  ASSERT_EQ(manifold.AmbientSize(), kPoseSize);
  ASSERT_EQ(manifold.TangentSize(), 6);
  for (const Case& c : cases()) {
    Jacobian ambient;
    transform_point(c.pose.data(), c.X, &ambient);
    Eigen::Matrix<double, kPoseSize, 6, Eigen::RowMajor> plus_jacobian;
    manifold.PlusJacobian(c.pose.data(), plus_jacobian.data());
    const Eigen::Matrix<double, 3, 6> analytic = ambient * plus_jacobian;
    for (int k = 0; k < 6; ++k) {
      Eigen::Vector3d moved[2];
      for (int s = 0; s < 2; ++s) {
        Eigen::Matrix<double, 6, 1> delta = Eigen::Matrix<double, 6, 1>::Zero();
        delta[k] = s == 0 ? kStep : -kStep;
        Pose p;
        manifold.Plus(c.pose.data(), delta.data(), p.data());
        moved[s] = from_w_first(p.data()).toRotationMatrix() * c.X + p.tail<3>();
      }
      const Eigen::Vector3d numeric = (moved[0] - moved[1]) / (2 * kStep);
      EXPECT_LT((analytic.col(k) - numeric).norm(), kNumericTolerance * (1 + c.X.norm())) << "tangent " << k;
    }
  }
}

TEST(Transforms, ComposeAndInverseMatchEigenIsometry) {
  const std::vector<Case> cs = cases();
  for (std::size_t k = 0; k + 1 < cs.size(); ++k) {
    const Pose& a = cs[k].pose;
    const Pose& b = cs[k + 1].pose;
    const Eigen::Isometry3d ab = isometry(a) * isometry(b);
    const Pose c = compose(a, b);
    EXPECT_NEAR(c.head<4>().norm(), 1.0, kTolerance);
    EXPECT_LT((isometry(c).matrix() - ab.matrix()).cwiseAbs().maxCoeff(), kTolerance * (1 + ab.matrix().norm()));
    EXPECT_LT((transform_point(c, cs[k].X) - transform_point(a, transform_point(b, cs[k].X))).norm(),
              kTolerance * (1 + cs[k].X.norm() + ab.translation().norm()));
    const Eigen::Isometry3d a_inv = isometry(a).inverse();
    const Pose i = inverse(a);
    EXPECT_NEAR(i.head<4>().norm(), 1.0, kTolerance);
    EXPECT_LT((isometry(i).matrix() - a_inv.matrix()).cwiseAbs().maxCoeff(), kTolerance * (1 + a_inv.matrix().norm()));
    const Pose round = compose(a, inverse(a));
    EXPECT_LT(pose_rotation(round).angularDistance(Eigen::Quaterniond::Identity()), kTolerance);
    EXPECT_LT(pose_translation(round).norm(), kTolerance * (1 + pose_translation(a).norm()));
  }
}

TEST(Transforms, ComposeWithTheIdentityIsExactAndNormalises) {
  for (const Case& c : cases()) {
    const Pose left = compose(identity_pose(), c.pose), right = compose(c.pose, identity_pose());
    EXPECT_LT((left - c.pose).cwiseAbs().maxCoeff(), kTolerance);
    EXPECT_LT((right - c.pose).cwiseAbs().maxCoeff(), kTolerance);
  }
  Pose unnormalised = cases().front().pose;
  unnormalised.head<4>() *= 3.0;
  const Pose c = compose(unnormalised, identity_pose());
  EXPECT_NEAR(c.head<4>().norm(), 1.0, kTolerance);
  EXPECT_LT((c - cases().front().pose).cwiseAbs().maxCoeff(), kTolerance);
}

}  // namespace
