// Checks of a calibration's inputs, shared by every model. Each throws
// std::invalid_argument naming the field and the problem.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "conica/calib/pose.hpp"
#include "conica/calib/problem.hpp"

namespace conica::calib::detail {

/// Ids, frames and cameras in range, finite values, no (camera, frame, point)
/// twice, every frame observed at least once.
void check_observations(const Target& target, const std::vector<Observation>& observations, int num_frames);

/// Finite values and a quaternion of non-zero norm.
void check_poses(const std::vector<Pose>& poses);

/// SolverOptions' numbers in range.
void check_options(const SolverOptions& options);

/// Indices of `fixed` among `param_names`, sorted, each once.
std::vector<int> fixed_indices(const std::vector<std::string>& fixed, const std::vector<std::string>& param_names,
                               const std::string& model);

/// Initial params inside [lower, upper] (the model's optimiser bounds).
void check_bounds(const std::vector<double>& params, const std::vector<std::string>& param_names,
                  const std::vector<double>& lower, const std::vector<double>& upper, const std::string& model);

}  // namespace conica::calib::detail
