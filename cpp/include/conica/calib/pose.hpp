// conica/calib/pose.hpp — a board pose T_cam_board and its solver block.
//
// X_cam = R(q) X_board + t. The solver keeps a pose as one 7-vector in
// Eigen's quaternion storage order, (qx qy qz qw tx ty tz), so that Ceres'
// EigenQuaternionManifold x EuclideanManifold<3> is its manifold (see
// problem.hpp). The rotation of a point by a unit quaternion q = (v, w) is
//
//   R(q) X = X + 2 w (v x X) + 2 v x (v x X),
//
// and its derivative with respect to the four quaternion coordinates is
//
//   d/dv = 2 (-w [X]x + (v.X) I + v X^T - 2 X v^T),   d/dw = 2 (v x X).
//
// Off the unit sphere this formula is a smooth extension of the rotation; the
// manifold's Plus Jacobian is tangent to the sphere, so the chained Jacobian
// Ceres forms is the exact derivative on the manifold.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>

#include "conica/types.hpp"

namespace conica::calib {

/// T_cam_board: maps board points into the camera frame.
struct Pose {
  Eigen::Quaterniond q_cam_board = Eigen::Quaterniond::Identity();
  Eigen::Vector3d t_cam_board = Eigen::Vector3d::Zero();
};

inline constexpr int kPoseBlockSize = 7;    ///< qx qy qz qw tx ty tz
inline constexpr int kPoseTangentSize = 6;  ///< rotation, translation

using PoseBlock = std::array<double, kPoseBlockSize>;

inline PoseBlock to_block(const Pose& pose) {
  const Eigen::Quaterniond q = pose.q_cam_board.normalized();
  return {q.x(), q.y(), q.z(), q.w(), pose.t_cam_board[0], pose.t_cam_board[1], pose.t_cam_board[2]};
}

inline Pose from_block(const PoseBlock& b) {
  Pose pose;
  pose.q_cam_board = Eigen::Quaterniond(b[3], b[0], b[1], b[2]).normalized();
  pose.t_cam_board = Eigen::Vector3d(b[4], b[5], b[6]);
  return pose;
}

/// X_cam = R(q) X + t for a pose block, and, when asked, d X_cam / d block
/// (3 x 7, ambient coordinates; see the header comment).
template <typename S>
Vec3<S> transform_point(const S* block, const Vec3<S>& X,
                        Eigen::Matrix<S, 3, kPoseBlockSize, Eigen::RowMajor>* d_Xc_d_block = nullptr) {
  const Eigen::Map<const Vec3<S>> v(block);
  const S& w = block[3];
  const Eigen::Map<const Vec3<S>> t(block + 4);
  const Vec3<S> v_x_X = v.cross(X);
  const Vec3<S> Xc = X + S(2) * (w * v_x_X + v.cross(v_x_X)) + t;
  if (d_Xc_d_block) {
    Eigen::Matrix<S, 3, 3> X_hat;
    X_hat << S(0), -X[2], X[1],  //
        X[2], S(0), -X[0],       //
        -X[1], X[0], S(0);
    d_Xc_d_block->template leftCols<3>() =
        S(2) * (-w * X_hat + v.dot(X) * Eigen::Matrix<S, 3, 3>::Identity() + v * X.transpose() -
                S(2) * X * v.transpose());
    d_Xc_d_block->col(3) = S(2) * v_x_X;
    d_Xc_d_block->template rightCols<3>().setIdentity();
  }
  return Xc;
}

}  // namespace conica::calib
