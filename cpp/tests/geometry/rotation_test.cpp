// The rotation convention of conica/geometry/rotation.hpp, against columns
// worked by hand from Ry(yaw) Rx(pitch) Rz(roll) (x right, y down, z forward).
#include "conica/geometry/rotation.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

namespace {

using conica::geometry::rotation_source_from_virtual;
using Eigen::Vector3d;

constexpr double kHalfTurn = 1.57079632679489661923;  // 90 deg
constexpr double kExact = 1e-15;                      // cos(pi/2) rounds to 6e-17

void expect_near(const Vector3d& got, const Vector3d& want) {
  EXPECT_NEAR((got - want).norm(), 0.0, kExact) << got.transpose() << " vs " << want.transpose();
}

TEST(Rotation, PositiveYawLooksRight) {
  expect_near(rotation_source_from_virtual(kHalfTurn, 0, 0) * Vector3d::UnitZ(), Vector3d::UnitX());
}

TEST(Rotation, PositivePitchLooksUp) {
  expect_near(rotation_source_from_virtual(0, kHalfTurn, 0) * Vector3d::UnitZ(), -Vector3d::UnitY());
}

TEST(Rotation, PositiveRollTurnsTheViewXAxisTowardY) {
  expect_near(rotation_source_from_virtual(0, 0, kHalfTurn) * Vector3d::UnitX(), Vector3d::UnitY());
}

TEST(Rotation, YawComesBeforePitch) {
  const auto R = rotation_source_from_virtual(kHalfTurn, kHalfTurn, 0);
  expect_near(R * Vector3d::UnitZ(), -Vector3d::UnitY());
  expect_near(R * Vector3d::UnitX(), -Vector3d::UnitZ());
}

TEST(Rotation, IsOrthonormal) {
  const auto R = rotation_source_from_virtual(0.3, -0.7, 1.1);
  EXPECT_NEAR((R * R.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-15);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-15);
}

}  // namespace
