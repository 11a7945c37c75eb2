// conica/calib/problem.hpp — the data of a calibration (the paper's eq. 52):
// a target of known 3-D points, observations of them keyed by
// (camera, frame, point id), and the options of the solve.
//
//   E = sum_i sum_j rho(|f(T_j X_i, alpha) - p_ij|^2)          (eq. 52)
//
// with T_j = T_cam_board of frame j, alpha the intrinsics of the camera model
// f and rho the robust loss (identity for Loss::kNone).
//
// One camera is solved today; the keys already carry a camera index so that
// rigs (one T_cam_rig per camera) fit without changing the observation
// layout. Several boards with known relative poses are one Target whose ids
// run over all of them.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace conica::calib {

/// A set of known 3-D points in the target frame; a point's id is its index.
struct Target {
  std::vector<Eigen::Vector3d> points;
};

/// One detected target point in one image.
struct Observation {
  int camera = 0;       ///< index of the camera (only 0 is supported yet)
  int frame = 0;        ///< index of the frame, i.e. of its pose T_cam_board
  int point = 0;        ///< id of the target point
  Eigen::Vector2d uv;   ///< measured pixel, OpenCV's pixel-centre convention
};

enum class Loss { kNone, kHuber, kCauchy };

struct SolverOptions {
  std::vector<std::string> fixed;  ///< names of intrinsics held at their initial value
  Loss loss = Loss::kHuber;
  double loss_scale_px = 1.0;      ///< where the robust loss leaves the quadratic, pixels
  int max_iterations = 100;
  bool fix_poses = false;
  bool compute_covariance = true;
  int threads = 2;
};

/// Parses "none", "huber" or "cauchy"; throws std::invalid_argument otherwise.
Loss parse_loss(const std::string& name);

}  // namespace conica::calib
