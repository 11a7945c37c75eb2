// conica/geometry/rotation.hpp — the rotation of a virtual camera from yaw,
// pitch and roll.
//
// Convention (docs/geometry.md): in the camera frame of docs/conventions.md
// (z forward, x right, y down), the virtual camera is the source camera turned
// first by yaw about its y axis, then by pitch about the new x axis, then by
// roll about the new z axis:
//
//   R_source_from_virtual = Ry(yaw) Rx(pitch) Rz(roll),
//
// which maps a ray of the virtual camera into the source camera's frame
// (ray_source = R_source_from_virtual ray_virtual). Right-handed rotations, so
// a positive yaw turns the view to the right (+x), a positive pitch turns it
// up (-y, since y points down), and a positive roll turns the virtual image's
// x axis toward its y axis, so the scene appears turned counter-clockwise.
// OpenCV's rectification matrix R (cv::fisheye::initUndistortRectifyMap) is
// the inverse, R_virtual_from_source.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace conica::geometry {

using Mat33 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

/// Ry(yaw) Rx(pitch) Rz(roll), angles in radians (see the header comment).
inline Mat33 rotation_source_from_virtual(double yaw, double pitch, double roll) {
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  const double cp = std::cos(pitch), sp = std::sin(pitch);
  const double cr = std::cos(roll), sr = std::sin(roll);
  Mat33 Ry, Rx, Rz;
  Ry << cy, 0, sy,  //
      0, 1, 0,      //
      -sy, 0, cy;
  Rx << 1, 0, 0,   //
      0, cp, -sp,  //
      0, sp, cp;
  Rz << cr, -sr, 0,  //
      sr, cr, 0,     //
      0, 0, 1;
  return Ry * Rx * Rz;
}

}  // namespace conica::geometry
