// Checks of a calibration problem's inputs, shared by every model. Each
// throws std::invalid_argument naming the field and the problem.
#pragma once

#include <vector>

#include "conica/calib/problem.hpp"
#include "conica/calib/solve.hpp"

namespace conica::calib::detail {

/// Cameras, targets, observations, poses and options of a solve:
/// - at least one camera; camera 0's T_cam_rig the identity (it is the rig frame);
/// - every camera's fixed names among its parameters, its intrinsics inside the model's bounds and
///   domain (Camera::params_valid: finite, fu, fv > 0, ...);
/// - finite target points, extrinsics and view poses, quaternions of non-zero norm;
/// - observations with camera, frame, target and point in range, finite pixels, no
///   (camera, frame, target, point) twice; `use` empty or one flag per observation;
/// - every used observation's view posed;
/// - the options' numbers in range.
void check_problem(const Problem& problem, const SolveOptions& options, const std::vector<bool>& use);

/// Indices of the camera's fixed parameters (CameraSetup::fixed) in its
/// model's order, sorted, each once; throws for a name the model lacks.
std::vector<int> fixed_indices(const CameraSetup& camera);

}  // namespace conica::calib::detail
