// The solve of eq. 52 for one camera model (conica/calib/solve.hpp has the
// contract); solve.cpp dispatches the model name to this template once.
#pragma once

#include <ceres/ceres.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "conica/calib/corner_cost.hpp"
#include "conica/calib/pose.hpp"
#include "conica/calib/problem.hpp"
#include "conica/calib/solve.hpp"
#include "covariance.hpp"
#include "validate.hpp"

namespace conica::calib::detail {

inline constexpr double kFunctionTolerance = 1e-10, kParameterTolerance = 1e-10;

using PoseManifold = ceres::ProductManifold<ceres::EigenQuaternionManifold, ceres::EuclideanManifold<3>>;

/// Ceres' loss of that kind and scale (pixels); nullptr for Loss::kNone.
inline std::unique_ptr<ceres::LossFunction> make_loss(Loss loss, double scale_px) {
  switch (loss) {
    case Loss::kHuber:
      return std::make_unique<ceres::HuberLoss>(scale_px);
    case Loss::kCauchy:
      return std::make_unique<ceres::CauchyLoss>(scale_px);
    case Loss::kNone:
      break;
  }
  return nullptr;
}

/// Throws unless every observation projects validly from the initial guess:
/// Ceres could not take a first step, and the caller's initialisation is wrong.
template <typename Camera>
void check_initial_projections(const Camera& camera, const Target& target, const std::vector<Observation>& observations,
                               const std::vector<PoseBlock>& poses) {
  std::size_t invalid = 0, first = 0;
  for (std::size_t k = 0; k < observations.size(); ++k) {
    const Observation& o = observations[k];
    Vec2<double> uv;
    if (!camera.project(transform_point(poses[o.frame].data(), target.points[o.point]), uv) && invalid++ == 0) first = k;
  }
  if (invalid > 0) {
    throw std::invalid_argument(std::to_string(invalid) + " observations do not project validly from the initial " +
                                Camera::kName + " parameters and poses (the first: frame " +
                                std::to_string(observations[first].frame) + ", point " +
                                std::to_string(observations[first].point) + ")");
  }
}

/// The projections of every observation at the solution; NaN where invalid.
template <typename Camera>
void fill_residuals(const Camera& camera, const Target& target, const std::vector<Observation>& observations,
                    const std::vector<PoseBlock>& poses, CalibrationResult& result) {
  result.residuals.resize(observations.size());
  result.valid.resize(observations.size());
  for (std::size_t k = 0; k < observations.size(); ++k) {
    const Observation& o = observations[k];
    Vec2<double> uv;
    result.valid[k] = camera.project(transform_point(poses[o.frame].data(), target.points[o.point]), uv);
    result.residuals[k] = result.valid[k] ? Eigen::Vector2d(uv - o.uv)
                                          : Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  }
}

template <typename Camera>
CalibrationResult solve_model(const std::vector<double>& initial_params, const Target& target,
                              const std::vector<Observation>& observations, const std::vector<Pose>& initial_poses,
                              const SolverOptions& options) {
  constexpr int N = Camera::kNumParams;
  const std::string model = Camera::kName;
  const std::vector<std::string> names(Camera::kParamNames.begin(), Camera::kParamNames.end());
  const std::vector<double> lower(Camera::kLowerBounds.begin(), Camera::kLowerBounds.end());
  const std::vector<double> upper(Camera::kUpperBounds.begin(), Camera::kUpperBounds.end());
  if (initial_params.size() != static_cast<std::size_t>(N)) {
    throw std::invalid_argument("params: " + model + " takes " + std::to_string(N) + " parameters, got " +
                                std::to_string(initial_params.size()));
  }
  std::string why;
  const typename Camera::Params p0 = Eigen::Map<const typename Camera::Params>(initial_params.data());
  if (!Camera::params_valid(p0, &why)) throw std::invalid_argument(model + ": initial parameters: " + why);
  check_bounds(initial_params, names, lower, upper, model);
  check_options(options);
  check_poses(initial_poses);
  check_observations(target, observations, static_cast<int>(initial_poses.size()));
  const std::vector<int> fixed = fixed_indices(options.fixed, names, model);

  const int num_frames = static_cast<int>(initial_poses.size());
  std::vector<double> intrinsics = initial_params;
  std::vector<PoseBlock> poses;
  for (const Pose& p : initial_poses) poses.push_back(to_block(p));
  check_initial_projections(Camera(p0), target, observations, poses);

  // The loss and the manifolds are shared by many blocks and outlive the
  // problem, which does not own them.
  const std::unique_ptr<ceres::LossFunction> loss = make_loss(options.loss, options.loss_scale_px);
  PoseManifold pose_manifold;
  std::optional<ceres::SubsetManifold> intrinsics_manifold;
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  for (const Observation& o : observations) {
    problem.AddResidualBlock(new CornerCost<Camera>(target.points[o.point], o.uv), loss.get(), intrinsics.data(),
                             poses[o.frame].data());
  }
  for (PoseBlock& pose : poses) {
    problem.SetManifold(pose.data(), &pose_manifold);
    if (options.fix_poses) problem.SetParameterBlockConstant(pose.data());
  }
  if (static_cast<int>(fixed.size()) == N) {
    problem.SetParameterBlockConstant(intrinsics.data());
  } else {
    if (!fixed.empty()) {
      intrinsics_manifold.emplace(N, fixed);
      problem.SetManifold(intrinsics.data(), &*intrinsics_manifold);
    }
    for (int i = 0; i < N; ++i) {
      if (std::isfinite(lower[i])) problem.SetParameterLowerBound(intrinsics.data(), i, lower[i]);
      if (std::isfinite(upper[i])) problem.SetParameterUpperBound(intrinsics.data(), i, upper[i]);
    }
  }

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_SCHUR;
  solver_options.max_num_iterations = options.max_iterations;
  // Tighter than Ceres' defaults (1e-6, 1e-8): a calibration is small, and
  // correlated distortion terms (kb4's k1..k4) need the last few iterations.
  solver_options.function_tolerance = kFunctionTolerance;
  solver_options.parameter_tolerance = kParameterTolerance;
  solver_options.num_threads = options.threads;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  const auto start = std::chrono::steady_clock::now();
  ceres::Solve(solver_options, &problem, &summary);
  const auto stop = std::chrono::steady_clock::now();

  CalibrationResult result;
  result.params = intrinsics;
  for (const PoseBlock& b : poses) result.poses.push_back(from_block(b));
  fill_residuals(Camera(Eigen::Map<const typename Camera::Params>(intrinsics.data())), target, observations, poses,
                 result);
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  result.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  result.message = summary.message;
  result.solve_s = std::chrono::duration<double>(stop - start).count();

  if (!options.compute_covariance) {
    result.covariance_message = "not computed (compute_covariance is false)";
  } else if (!summary.IsSolutionUsable()) {
    result.covariance_message = "not computed: the solve failed (" + summary.message + ")";
  } else {
    const long dof = (N - static_cast<long>(fixed.size())) + (options.fix_poses ? 0L : 6L * num_frames);
    const long redundancy = 2L * static_cast<long>(observations.size()) - dof;
    if (redundancy <= 0) {
      result.covariance_message = "not computed: 2 M = " + std::to_string(2 * observations.size()) +
                                  " residuals do not exceed the " + std::to_string(dof) + " free parameters";
    } else {
      const double sigma2 = 2.0 * summary.final_cost / static_cast<double>(redundancy);
      CovarianceOutcome c = intrinsics_covariance(problem, intrinsics.data(), N, sigma2, options.threads);
      result.covariance = std::move(c.matrix);
      result.covariance_message = std::move(c.message);
    }
  }
  return result;
}

}  // namespace conica::calib::detail
