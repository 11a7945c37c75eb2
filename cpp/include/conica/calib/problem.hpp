// conica/calib/problem.hpp — what a calibration solves (the paper's eq. 52,
// generalised to rigs and several targets):
//
//   E = sum_k rho(|f_c(T_c_rig T_rig_t(j) X_t,i(b_t) , alpha_c) - p_k|^2)      (eq. 52)
//
// over the observations k = (camera c, frame j, target t, point i) with
// measured pixel p_k; f_c is camera c's model with intrinsics alpha_c,
// T_c_rig its extrinsics (camera 0 defines the rig frame: identity, held
// fixed), T_rig_t(j) the pose of target t in frame j (one "view"), and rho the
// robust loss; X_t,i(b_t) is the target's point i bent by the target's bow b_t
// (Target below; one bow b_t,g per bow group g of
// the target, a board of it; b = 0 for a rigid target). A single camera and one checkerboard is the smallest case: one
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

/// Parameters of a target's deformation: mrcal's two parabolic bow terms.
inline constexpr int kBowSize = 2;
using Bow = Eigen::Matrix<double, kBowSize, 1>;
/// How a bow moves one point: X(b) = X + B b.
using BowBasis = Eigen::Matrix<double, 3, kBowSize>;

/// A set of known 3-D points in the target's frame (a planar board, several
/// boards with known relative poses, ...); a point's id is its index.
///
/// A target may bow: point i is then points[i] + bow_basis[i] * b_g(i), linear
/// in the bow b_g of the point's bow group g(i) (kBowSize values in the
/// target's units), which is solved with everything else when solve_bow is
/// set. A planar board is one group; a target of several boards has one group
/// per board, each bowing on its own (bow_group[i] = the board of point i).
/// For a planar board of corners spanning x in [x0, x1] and y in [y0, y1]
/// (mrcal's calobject_warp),
///
///   B_i = e_z [1 - xr_i^2, 1 - yr_i^2],   xr = (2 x - x0 - x1) / (x1 - x0), yr likewise:
///
/// b_x and b_y are the heights of the board's middle above its edges, along
/// its normal. conica.bow computes the basis; an empty basis is a rigid target.
struct Target {
  std::vector<Eigen::Vector3d> points;
  std::vector<BowBasis> bow_basis;    ///< per point, or empty: the target does not bow
  std::vector<int> bow_group;         ///< per point its bow group in [0, bow.size()), or empty: all in group 0
  std::vector<Bow> bow{Bow::Zero()};  ///< per bow group: its initial bow
  bool solve_bow = false;             ///< solve the bows (needs a basis); else they are held

  /// The number of bow groups (one bow each).
  int num_bow_groups() const { return static_cast<int>(bow.size()); }
  /// The bow group of point i.
  int group(int i) const { return bow_group.empty() ? 0 : bow_group[i]; }
  /// Point i of the target bent by the bows `b` (one per group).
  Eigen::Vector3d point(int i, const std::vector<Bow>& b) const {
    return bow_basis.empty() ? points[i] : Eigen::Vector3d(points[i] + bow_basis[i] * b[group(i)]);
  }
  /// Point i of a target of one bow group bent by `b`.
  Eigen::Vector3d point(int i, const Bow& b) const { return point(i, std::vector<Bow>{b}); }
  /// The basis of point i (zero for a rigid target).
  BowBasis basis(int i) const { return bow_basis.empty() ? BowBasis::Zero() : bow_basis[i]; }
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
