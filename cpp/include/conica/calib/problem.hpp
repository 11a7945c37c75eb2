// conica/calib/problem.hpp — what a calibration solves (the paper's eq. 52,
// generalised to rigs and several targets):
//
//   E = sum_k rho(|f_c(T_c_rig T_rig_t(j) X_t,i , alpha_c) - p_k|^2)      (eq. 52)
//
// over the observations k = (camera c, frame j, target t, point i) with
// measured pixel p_k; f_c is camera c's model with intrinsics alpha_c,
// T_c_rig its extrinsics (camera 0 defines the rig frame: identity, held
// fixed), T_rig_t(j) the pose of target t in frame j (one "view"), and rho the
// robust loss. A single camera and one checkerboard is the smallest case: one
// camera, one target, T_rig_target = T_cam_board per frame.
//
// Poses are conica::Pose (transforms.hpp: qw qx qy qz tx ty tz,
// target-from-source).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "conica/registry.hpp"
#include "conica/transforms.hpp"

namespace conica::calib {

/// A rigid set of known 3-D points in the target's frame (a planar board,
/// several boards with known relative poses, ...); a point's id is its index.
struct Target {
  std::vector<Eigen::Vector3d> points;
};

/// One camera of the problem: its model with the initial intrinsics, which
/// of them are held fixed (by name), and its extrinsics T_cam_rig.
struct CameraSetup {
  AnyCamera<double> camera;
  std::vector<std::string> fixed;
  Pose T_cam_rig = identity_pose();  ///< camera 0's is the rig frame: identity, never solved
};

/// One measured target point in one image.
struct Observation {
  int camera = 0;      ///< index into Problem::cameras
  int frame = 0;       ///< index of the frame (the instant of the rig's pose)
  int target = 0;      ///< index into Problem::targets
  int point = 0;       ///< id of the target point
  Eigen::Vector2d uv;  ///< measured pixel, OpenCV's pixel-centre convention
};

struct Problem {
  std::vector<CameraSetup> cameras;
  std::vector<Target> targets;
  int num_frames = 0;
  std::vector<Observation> observations;
  /// T_rig_target of every view, at view_index(frame, target); none where
  /// unknown (such a view is not solved, and its observations are not used).
  std::vector<std::optional<Pose>> T_rig_target;

  int num_views() const { return num_frames * static_cast<int>(targets.size()); }
  int view_index(int frame, int target) const { return frame * static_cast<int>(targets.size()) + target; }
  int view_of(const Observation& o) const { return view_index(o.frame, o.target); }
};

enum class Loss { kNone, kHuber, kCauchy };

/// Parses "none", "huber" or "cauchy"; throws std::invalid_argument otherwise.
Loss parse_loss(const std::string& name);

}  // namespace conica::calib
