// conica/calib/solve.hpp — the joint optimisation of a calibration problem
// (problem.hpp; the paper's eq. 52, section IV-A) with Ceres, and the robust
// fit built on it.
//
// solve(): one Ceres solve of every camera's free intrinsics, the extrinsics
// of cameras 1.., every posed view and the bow of each bow group (board) of
// each target that solves it (problem.hpp), from the observations in `use`:
//   * one residual block per observation (corner_cost.hpp), analytic
//     Jacobians, Ceres' Huber or Cauchy loss on each;
//   * poses on SO(3) x R^3 (QuaternionManifold x EuclideanManifold<3>),
//     intrinsics on a SubsetManifold holding the fixed ones, within the
//     model's kLowerBounds / kUpperBounds;
//   * DENSE_SCHUR: the view poses are eliminated and the reduced system holds
//     only the intrinsics and extrinsics (benchmarks/bench_solver.py);
//   * then each camera's covariance of its intrinsics (and of the extrinsics
//     and bows), (J^T J)^-1 scaled by
//     the residual variance sigma^2 = 2 cost / (2 M - dof), M the observations
//     used and dof the free parameters; fixed ones get zero rows and columns.
//
// robust_fit(): rounds of outlier rejection around solve(), in C++ so that a
// caller gets the whole fit from one call. Each round solves with the robust
// loss on the current inliers, then re-classifies every observation of the
// views still in use with the new state:
//   * an observation is an outlier when its residual norm exceeds
//     max(outlier_sigmas * sigma, min_outlier_px), sigma being the robust
//     per-axis standard deviation of its camera's inlier residuals (1.4826
//     times their median absolute value); for Gaussian noise a norm above
//     4 sigma has probability exp(-8) = 0.03 %, so good corners are almost
//     never dropped. One that does not project is an outlier too;
//   * a view is rejected when fewer than max(min_view_points,
//     min_view_inlier_fraction of its observations) remain inliers: its pose
//     did not fit, which is what a mislabelled or misdetected board looks like.
// Rounds stop when the classification no longer changes, or after
// max_rounds. A last solve without the loss on the inliers gives the
// least-squares estimate and its covariance.
//
// Bad input throws std::invalid_argument naming the field; data that leave
// fewer than min_views usable views throw CalibrationFailure.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "conica/calib/problem.hpp"

namespace conica::calib {

/// The data do not give a calibration (as opposed to malformed input).
class CalibrationFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SolveOptions {
  Loss loss = Loss::kHuber;
  double loss_scale_px = 1.0;  ///< where the robust loss leaves the quadratic, pixels
  int max_iterations = 100;
  bool compute_covariance = true;
  /// Ceres' threads. One is deterministic: with more, the order in which
  /// residual blocks are summed varies from run to run, and so do the last
  /// bits of the result (measured: 2e-6 relative in an ill-conditioned
  /// UCM-D's focal length). A calibration's problem is small, so one thread
  /// costs little (docs/benchmarks.md).
  int threads = 1;
};

/// The covariance of one camera's intrinsics (N x N, its parameter order).
struct Covariance {
  std::optional<Eigen::MatrixXd> matrix;  ///< none when it failed or was not asked
  std::string message;                    ///< why not, or how it was obtained
};

/// A problem's state after a solve.
struct Solution {
  std::vector<AnyCamera<double>> cameras;
  std::vector<Pose> T_cam_rig;
  std::vector<std::optional<Pose>> T_rig_target;  ///< per view, as Problem::T_rig_target
  /// Per observation, projected - observed at the solution; NaN where it does
  /// not project or its view has no pose. Computed for every observation of a
  /// posed view, also those not used in the solve.
  std::vector<Eigen::Vector2d> residuals;
  std::vector<Covariance> covariance;  ///< per camera
  /// Per camera, the 6 x 6 covariance of T_cam_rig in its tangent space:
  /// (d_theta, d_t), the rotation vector applied on the left (q <- exp(d_theta) q,
  /// Ceres' QuaternionManifold) in radians, then the translation in the
  /// target's units. None for camera 0, which defines the rig frame.
  std::vector<Covariance> extrinsics_covariance;
  std::vector<std::vector<Bow>> bow;  ///< per target, per bow group: its bow (the initial one where held)
  /// Per target, per bow group: kBowSize x kBowSize, where solved.
  std::vector<std::vector<Covariance>> bow_covariance;
  double initial_cost = 0.0;  ///< 1/2 sum rho(|r|^2), Ceres' convention
  double final_cost = 0.0;
  int iterations = 0;
  bool converged = false;  ///< Ceres terminated with CONVERGENCE
  std::string message;     ///< Ceres' termination message
  double solve_s = 0.0;    ///< wall time of ceres::Solve
};

/// One solve (see the header comment) from the observations where `use` is
/// true (empty: all of them). Every used observation's view must have a pose
/// and must project from the initial state; every posed view needs a used
/// observation, or it is left as it is.
Solution solve(const Problem& problem, const SolveOptions& options, const std::vector<bool>& use = {});

enum class PointStatus : std::uint8_t {
  kInlier = 0,
  kOutlier = 1,       ///< residual above the threshold
  kInvalid = 2,       ///< does not project at the solution
  kViewRejected = 3,  ///< its view was rejected or never had a pose
};

struct RobustOptions {
  SolveOptions solve;  ///< for the rounds; the last solve has no loss
  double outlier_sigmas = 4.0;
  double min_outlier_px = 1.0;
  int min_view_points = 6;
  double min_view_inlier_fraction = 0.5;
  int max_rounds = 5;
  int min_views = 3;
};

struct RobustFit {
  Solution solution;                       ///< the last, non-robust solve on the inliers
  std::vector<PointStatus> status;         ///< per observation
  std::vector<std::string> view_rejected;  ///< per view: why it was rejected; empty where used or never posed
  std::vector<double> threshold_px;        ///< per camera, of the last round
  int rounds = 0;
  double solve_s = 0.0;  ///< Ceres time of every round and the last solve
};

/// The robust fit of the header comment. `inliers` (per observation; empty:
/// all) is the starting classification.
RobustFit robust_fit(const Problem& problem, const RobustOptions& options, const std::vector<bool>& inliers = {});

}  // namespace conica::calib
