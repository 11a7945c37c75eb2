// conica/calib/solve.hpp — the joint optimisation of the intrinsics and all
// board poses (the paper's eq. 52, section IV-A) with Ceres.
//
//   * one residual block per corner (corner_cost.hpp), analytic Jacobians,
//     Ceres' Huber or Cauchy loss on each;
//   * poses on the manifold SO(3) x R^3 (EigenQuaternionManifold x
//     EuclideanManifold<3>), intrinsics on a SubsetManifold holding the fixed
//     ones;
//   * the model's kLowerBounds / kUpperBounds where finite;
//   * a DENSE_SCHUR linear solver: the poses are eliminated and the reduced
//     system is only N x N (measured against SPARSE_SCHUR in
//     benchmarks/bench_solver.py);
//   * then the covariance of the free intrinsics, (J^T J)^-1 scaled by the
//     residual variance sigma^2 = 2 cost / (2 M - dof), M the valid corners
//     and dof the free parameters; fixed ones get zero rows and columns.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "conica/calib/pose.hpp"
#include "conica/calib/problem.hpp"

namespace conica::calib {

struct CalibrationResult {
  std::vector<double> params;              ///< the model's order
  std::vector<Pose> poses;                 ///< T_cam_board per frame
  std::vector<Eigen::Vector2d> residuals;  ///< projected - observed, per observation; NaN where invalid
  std::vector<bool> valid;                 ///< whether each observation projects at the solution
  double initial_cost = 0.0;               ///< 1/2 sum rho(|r|^2), Ceres' convention
  double final_cost = 0.0;
  int iterations = 0;
  bool converged = false;                  ///< Ceres terminated with CONVERGENCE
  std::string message;                     ///< Ceres' termination message
  double solve_s = 0.0;                    ///< wall time of ceres::Solve
  std::optional<Eigen::MatrixXd> covariance;  ///< N x N, or none when it failed or was not asked
  std::string covariance_message;
};

/// Solves eq. 52 for the registered model `model` (e.g. "eucm") from the
/// initial `params` and `poses` (one per frame; every frame needs at least one
/// observation). Throws std::invalid_argument for an unknown model, a wrong
/// parameter count, initial parameters outside the model's domain or bounds,
/// an unknown fixed name, observations out of range or duplicated, a frame
/// without observations, or a corner that does not project at the start.
CalibrationResult solve_calibration(std::string_view model, const std::vector<double>& params,
                                    const Target& target, const std::vector<Observation>& observations,
                                    const std::vector<Pose>& poses, const SolverOptions& options);

}  // namespace conica::calib
