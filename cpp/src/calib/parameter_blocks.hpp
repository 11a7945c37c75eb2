// The parameter blocks of one solve, every one in a single buffer in a fixed
// order: each camera's intrinsics, each camera's T_cam_rig, each target's
// bow per bow group, each view's T_rig_target. Ceres orders parameter blocks by their
// address (the columns of its covariance's QR among others), so blocks in
// separate allocations, whose order the heap decides, changed the last bits
// of a covariance between two solves of the same problem in one process.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "conica/calib/problem.hpp"
#include "state.hpp"

namespace conica::calib::detail {

class ParameterBlocks {
 public:
  /// The problem's initial state (poses normalised).
  explicit ParameterBlocks(const Problem& problem) {
    const std::size_t C = problem.cameras.size();
    std::vector<std::vector<double>> intrinsics;
    std::size_t size = 0;
    for (const CameraSetup& c : problem.cameras) {
      intrinsics.push_back(params_of(c.camera));
      size += intrinsics.back().size();
    }
    size += kPoseSize * (C + problem.T_rig_target.size()) + kBowSize * num_bow_groups(problem);
    values_.reserve(size);  // never reallocated: the blocks' addresses are Ceres' keys
    for (const auto& p : intrinsics) intrinsics_.push_back(append(p.data(), p.size()));
    for (const CameraSetup& c : problem.cameras)
      T_cam_rig_.push_back(append(normalized(c.T_cam_rig).data(), kPoseSize));
    for (const Target& t : problem.targets) {
      bow_.emplace_back();
      for (const Bow& b : t.bow) bow_.back().push_back(append(b.data(), kBowSize));
    }
    for (const auto& p : problem.T_rig_target) {
      T_rig_target_.push_back(p ? std::optional<std::size_t>(append(normalized(*p).data(), kPoseSize)) : std::nullopt);
    }
    sizes_.reserve(C);
    for (const auto& p : intrinsics) sizes_.push_back(static_cast<int>(p.size()));
  }
  ParameterBlocks(const ParameterBlocks&) = delete;
  ParameterBlocks& operator=(const ParameterBlocks&) = delete;

  double* intrinsics(int c) { return &values_[intrinsics_[c]]; }
  int intrinsics_size(int c) const { return sizes_[c]; }
  double* T_cam_rig(int c) { return &values_[T_cam_rig_[c]]; }
  /// Target t's bow group g.
  double* bow(std::size_t t, int g) { return &values_[bow_[t][g]]; }
  /// nullptr where the view has no pose.
  double* T_rig_target(int v) { return T_rig_target_[v] ? &values_[*T_rig_target_[v]] : nullptr; }
  bool has_pose(int v) const { return T_rig_target_[v].has_value(); }

  /// The blocks' values as a solution's cameras, poses and bows.
  void into(const Problem& problem, Solution& s) const {
    for (std::size_t c = 0; c < problem.cameras.size(); ++c) {
      const double* p = &values_[intrinsics_[c]];
      s.cameras.push_back(with_params(problem.cameras[c].camera, std::vector<double>(p, p + sizes_[c])));
      s.T_cam_rig.push_back(normalized(Eigen::Map<const Pose>(&values_[T_cam_rig_[c]])));
    }
    for (const auto& at : T_rig_target_) {
      s.T_rig_target.push_back(at ? std::optional<Pose>(normalized(Eigen::Map<const Pose>(&values_[*at])))
                                  : std::nullopt);
    }
    for (const auto& groups : bow_) {
      s.bow.emplace_back();
      for (std::size_t at : groups) s.bow.back().push_back(Eigen::Map<const Bow>(&values_[at]));
    }
  }

 private:
  std::size_t append(const double* v, std::size_t n) {
    const std::size_t at = values_.size();
    values_.insert(values_.end(), v, v + n);
    return at;
  }

  static std::size_t num_bow_groups(const Problem& problem) {
    std::size_t n = 0;
    for (const Target& t : problem.targets) n += t.bow.size();
    return n;
  }

  std::vector<double> values_;
  std::vector<std::size_t> intrinsics_, T_cam_rig_;
  std::vector<std::vector<std::size_t>> bow_;  ///< per target, per bow group
  std::vector<std::optional<std::size_t>> T_rig_target_;
  std::vector<int> sizes_;
};

}  // namespace conica::calib::detail
