// One Ceres solve of a calibration problem (conica/calib/solve.hpp has the
// contract). Cameras cross as AnyCamera; each observation's residual block is
// made for its camera's model type once, so the inner loop is the model's
// template.
#include "conica/calib/solve.hpp"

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
#include "conica/calib/prior_cost.hpp"
#include "covariance.hpp"
#include "parameter_blocks.hpp"
#include "state.hpp"
#include "validate.hpp"

namespace conica::calib {
namespace {

// Tighter than Ceres' defaults (1e-6, 1e-8): a calibration is small, and
// correlated distortion terms (kb4's k1..k4) need the last few iterations.
inline constexpr double kFunctionTolerance = 1e-10, kParameterTolerance = 1e-10;

using PoseManifold = ceres::ProductManifold<ceres::QuaternionManifold, ceres::EuclideanManifold<3>>;

/// Ceres' loss of that kind and scale (pixels); nullptr for Loss::kNone.
std::unique_ptr<ceres::LossFunction> make_loss(Loss loss, double scale_px) {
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

/// Throws unless every used observation projects from the initial state:
/// Ceres could not take a first step, and the caller's initialisation is wrong.
void check_initial_projections(const Problem& problem, const std::vector<bool>& use) {
  const std::vector<Eigen::Vector2d> start = detail::initial_residuals(problem);
  std::size_t invalid = 0, first = 0;
  for (std::size_t k = 0; k < start.size(); ++k) {
    if ((use.empty() || use[k]) && !start[k].allFinite() && invalid++ == 0) first = k;
  }
  if (invalid > 0) {
    const Observation& o = problem.observations[first];
    throw std::invalid_argument(std::to_string(invalid) +
                                " observations do not project validly from the initial intrinsics and poses (the "
                                "first: camera " +
                                std::to_string(o.camera) + ", frame " + std::to_string(o.frame) + ", target " +
                                std::to_string(o.target) + ", point " + std::to_string(o.point) + ")");
  }
}

}  // namespace

Solution solve(const Problem& problem, const SolveOptions& options, const std::vector<bool>& use) {
  detail::check_problem(problem, options, use);
  check_initial_projections(problem, use);
  const int num_cameras = static_cast<int>(problem.cameras.size());
  const int num_views = problem.num_views();

  // The parameter blocks: Ceres changes them in place.
  detail::ParameterBlocks blocks(problem);
  const std::size_t num_targets = problem.targets.size();

  // The loss and the manifolds are shared by many blocks and outlive the
  // problem, which does not own them.
  const std::unique_ptr<ceres::LossFunction> loss = make_loss(options.loss, options.loss_scale_px);
  PoseManifold pose_manifold;
  std::vector<std::unique_ptr<ceres::SubsetManifold>> intrinsics_manifolds(num_cameras);
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem ceres_problem(problem_options);
  std::vector<bool> view_solved(num_views, false), camera_solved(num_cameras, false),
      target_solved(problem.targets.size(), false);
  long used = 0;
  for (std::size_t k = 0; k < problem.observations.size(); ++k) {
    if (!use.empty() && !use[k]) continue;
    const Observation& o = problem.observations[k];
    const int v = problem.view_of(o);
    const Target& target = problem.targets[o.target];
    const Eigen::Vector3d& X = target.points[o.point];
    const BowBasis B = target.basis(o.point);
    double* bow = blocks.bow(o.target, target.group(o.point));
    std::visit(
        [&](const auto& camera) {
          using Camera = std::decay_t<decltype(camera)>;
          if (o.camera == 0) {
            ceres_problem.AddResidualBlock(new CornerCost<Camera>(X, o.uv, B), loss.get(), blocks.intrinsics(0),
                                           blocks.T_rig_target(v), bow);
          } else {
            ceres_problem.AddResidualBlock(new RigCornerCost<Camera>(X, o.uv, B), loss.get(),
                                           blocks.intrinsics(o.camera), blocks.T_cam_rig(o.camera),
                                           blocks.T_rig_target(v), bow);
          }
        },
        problem.cameras[o.camera].camera);
    view_solved[v] = camera_solved[o.camera] = target_solved[o.target] = true;
    ++used;
  }
  long dof = 0;
  for (int v = 0; v < num_views; ++v) {
    if (!view_solved[v]) continue;
    ceres_problem.SetManifold(blocks.T_rig_target(v), &pose_manifold);
    dof += 6;
  }
  for (std::size_t t = 0; t < num_targets; ++t) {
    if (!target_solved[t]) continue;
    for (int g = 0; g < problem.targets[t].num_bow_groups(); ++g) {
      if (!ceres_problem.HasParameterBlock(blocks.bow(t, g))) continue;  // a group without used points
      if (problem.targets[t].solve_bow) {
        dof += kBowSize;
      } else {
        ceres_problem.SetParameterBlockConstant(blocks.bow(t, g));
      }
    }
  }
  for (int c = 0; c < num_cameras; ++c) {
    if (!camera_solved[c]) continue;
    if (c > 0) {
      ceres_problem.SetManifold(blocks.T_cam_rig(c), &pose_manifold);
      dof += 6;
    }
    const std::vector<int> fixed = detail::fixed_indices(problem.cameras[c]);
    std::visit(
        [&](const auto& camera) {
          using Camera = std::decay_t<decltype(camera)>;
          double* block = blocks.intrinsics(c);
          if constexpr (HasPrior<Camera>::value) ceres_problem.AddResidualBlock(new PriorCost<Camera>, nullptr, block);
          dof += Camera::kNumParams - static_cast<long>(fixed.size());
          if (static_cast<int>(fixed.size()) == Camera::kNumParams) {
            ceres_problem.SetParameterBlockConstant(block);
            return;
          }
          if (!fixed.empty()) {
            intrinsics_manifolds[c] = std::make_unique<ceres::SubsetManifold>(Camera::kNumParams, fixed);
            ceres_problem.SetManifold(block, intrinsics_manifolds[c].get());
          }
          for (int i = 0; i < Camera::kNumParams; ++i) {
            if (std::isfinite(Camera::kLowerBounds[i]))
              ceres_problem.SetParameterLowerBound(block, i, Camera::kLowerBounds[i]);
            if (std::isfinite(Camera::kUpperBounds[i]))
              ceres_problem.SetParameterUpperBound(block, i, Camera::kUpperBounds[i]);
          }
        },
        problem.cameras[c].camera);
  }

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_SCHUR;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = kFunctionTolerance;
  solver_options.parameter_tolerance = kParameterTolerance;
  solver_options.num_threads = options.threads;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  const auto start = std::chrono::steady_clock::now();
  if (used > 0) ceres::Solve(solver_options, &ceres_problem, &summary);
  const auto stop = std::chrono::steady_clock::now();

  Solution solution;
  blocks.into(problem, solution);
  solution.initial_cost = summary.initial_cost;
  solution.final_cost = summary.final_cost;
  solution.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  solution.converged = summary.termination_type == ceres::CONVERGENCE;
  solution.message = used > 0 ? summary.message : "nothing to solve: no observation is used";
  solution.solve_s = std::chrono::duration<double>(stop - start).count();
  solution.residuals = detail::residuals(problem, solution);

  solution.covariance.assign(num_cameras, Covariance{});
  solution.extrinsics_covariance.assign(num_cameras, Covariance{});
  solution.extrinsics_covariance[0].message = "camera 0 defines the rig frame";
  solution.bow_covariance.resize(num_targets);
  const long redundancy = 2 * used - dof;
  // Why no covariance at all ("" when it is computed).
  std::string why_none;
  if (!options.compute_covariance) {
    why_none = "not computed (compute_covariance is false)";
  } else if (!summary.IsSolutionUsable()) {
    why_none = "not computed: the solve failed (" + summary.message + ")";
  } else if (redundancy <= 0) {
    why_none = "not computed: 2 M = " + std::to_string(2 * used) + " residuals do not exceed the " +
               std::to_string(dof) + " free parameters";
  }
  for (int c = 0; c < num_cameras; ++c) {
    const std::string why = camera_solved[c] ? why_none : "not computed: the camera has no used observations";
    solution.covariance[c].message = why;
    if (c > 0) solution.extrinsics_covariance[c].message = why;
  }
  for (std::size_t t = 0; t < num_targets; ++t) {
    for (int g = 0; g < problem.targets[t].num_bow_groups(); ++g) {
      Covariance c;
      c.message = !problem.targets[t].solve_bow ? "not computed: the target's bow is held"
                  : !target_solved[t]           ? "not computed: the target has no used observations"
                  : !ceres_problem.HasParameterBlock(blocks.bow(t, g))
                      ? "not computed: the bow group has no used observations"
                      : why_none;
      solution.bow_covariance[t].push_back(c);
    }
  }
  if (options.compute_covariance && summary.IsSolutionUsable() && redundancy > 0) {
    std::vector<detail::CovarianceBlock> wanted;
    std::vector<Covariance*> into;
    for (int c = 0; c < num_cameras; ++c) {
      if (!camera_solved[c]) continue;
      wanted.push_back({blocks.intrinsics(c), blocks.intrinsics_size(c)});
      into.push_back(&solution.covariance[c]);
      if (c == 0) continue;
      wanted.push_back({blocks.T_cam_rig(c), 6, true});
      into.push_back(&solution.extrinsics_covariance[c]);
    }
    for (std::size_t t = 0; t < num_targets; ++t) {
      if (!target_solved[t] || !problem.targets[t].solve_bow) continue;
      for (int g = 0; g < problem.targets[t].num_bow_groups(); ++g) {
        if (!ceres_problem.HasParameterBlock(blocks.bow(t, g))) continue;
        wanted.push_back({blocks.bow(t, g), kBowSize});
        into.push_back(&solution.bow_covariance[t][g]);
      }
    }
    const double sigma2 = 2.0 * summary.final_cost / static_cast<double>(redundancy);
    std::vector<Covariance> computed = detail::block_covariances(ceres_problem, wanted, sigma2, options.threads);
    for (std::size_t i = 0; i < into.size(); ++i) *into[i] = std::move(computed[i]);
    // QuaternionManifold's tangent is half the rotation vector (its Plus is
    // [cos |d|, sin |d| d / |d|] * q): scaled to the rotation vector itself.
    for (int c = 1; c < num_cameras; ++c) {
      auto& m = solution.extrinsics_covariance[c].matrix;
      if (!m) continue;
      m->topRows(3) *= 2.0;
      m->leftCols(3) *= 2.0;
    }
  }
  return solution;
}

}  // namespace conica::calib
