#include "validate.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>

namespace conica::calib::detail {
namespace {

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument(what); }

std::string join(const char* const* names, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += (i ? " " : "") + std::string(names[i]);
  return out;
}

void check_pose(const Pose& p, const std::string& what) {
  if (!p.allFinite()) fail(what + " is not finite");
  if (!(p.head<4>().norm() > 0.0)) fail(what + ": the quaternion is zero");
}

/// The camera's fixed names known, its intrinsics inside the model's bounds and domain.
void check_camera(const CameraSetup& setup, int c) {
  const std::string at = "cameras[" + std::to_string(c) + "]";
  fixed_indices(setup);
  std::visit(
      [&](const auto& camera) {
        using Camera = std::decay_t<decltype(camera)>;
        for (int i = 0; i < Camera::kNumParams; ++i) {
          const double v = camera.params()[i];
          if (std::isfinite(v) && !(v >= Camera::kLowerBounds[i] && v <= Camera::kUpperBounds[i])) {
            std::ostringstream s;
            s.precision(17);
            s << at << " (" << Camera::kName << "): initial " << Camera::kParamNames[i] << " = " << v
              << " is outside its bounds [" << Camera::kLowerBounds[i] << ", " << Camera::kUpperBounds[i] << "]";
            fail(s.str());
          }
        }
        // The bounds are closed and the domain need not be (fu = 0, double
        // sphere's xi = -1): a camera outside it fails Ceres' first evaluation.
        std::string why;
        if (!Camera::params_valid(camera.params(), &why)) fail(at + " (" + Camera::kName + "): " + why);
      },
      setup.camera);
  check_pose(setup.T_cam_rig, at + ".T_cam_rig");
  if (c == 0 && setup.T_cam_rig != identity_pose()) {
    fail("cameras[0].T_cam_rig must be the identity: camera 0 defines the rig frame");
  }
}

void check_options(const SolveOptions& options) {
  if (options.loss != Loss::kNone && !(options.loss_scale_px > 0.0 && std::isfinite(options.loss_scale_px))) {
    std::ostringstream s;
    s << "loss_scale_px must be a finite number > 0, got " << options.loss_scale_px;
    fail(s.str());
  }
  if (options.max_iterations < 0) fail("max_iterations must be >= 0, got " + std::to_string(options.max_iterations));
  if (options.threads < 1) fail("threads must be >= 1, got " + std::to_string(options.threads));
}

void check_range(const char* what, std::size_t k, int value, int size, const char* per) {
  if (value < 0 || value >= size) {
    fail("observation " + std::to_string(k) + ": " + what + " " + std::to_string(value) + " is outside [0, " +
         std::to_string(size) + ") (" + per + ")");
  }
}

}  // namespace

std::vector<int> fixed_indices(const CameraSetup& setup) {
  return std::visit(
      [&](const auto& camera) {
        using Camera = std::decay_t<decltype(camera)>;
        const auto& names = Camera::kParamNames;
        std::set<int> out;
        for (const auto& name : setup.fixed) {
          const auto it = std::find(names.begin(), names.end(), name);
          if (it == names.end()) {
            fail("fixed: '" + name + "' is not a parameter of " + Camera::kName +
                 " (parameters: " + join(names.data(), Camera::kNumParams) + ")");
          }
          out.insert(static_cast<int>(it - names.begin()));
        }
        return std::vector<int>(out.begin(), out.end());
      },
      setup.camera);
}

void check_problem(const Problem& problem, const SolveOptions& options, const std::vector<bool>& use) {
  check_options(options);
  const int num_cameras = static_cast<int>(problem.cameras.size());
  const int num_targets = static_cast<int>(problem.targets.size());
  if (num_cameras < 1) fail("cameras: at least one camera is needed");
  if (num_targets < 1) fail("targets: at least one target is needed");
  if (problem.num_frames < 1) fail("num_frames: at least one frame is needed");
  for (int c = 0; c < num_cameras; ++c) check_camera(problem.cameras[c], c);
  for (int t = 0; t < num_targets; ++t) {
    const Target& target = problem.targets[t];
    const std::string name = "targets[" + std::to_string(t) + "]";
    for (std::size_t i = 0; i < target.points.size(); ++i) {
      if (!target.points[i].allFinite()) fail(name + ".points[" + std::to_string(i) + "] is not finite");
    }
    if (!target.bow_basis.empty() && target.bow_basis.size() != target.points.size()) {
      fail(name + ".bow_basis: " + std::to_string(target.bow_basis.size()) + " entries for " +
           std::to_string(target.points.size()) + " points (one per point, or none)");
    }
    for (std::size_t i = 0; i < target.bow_basis.size(); ++i) {
      if (!target.bow_basis[i].allFinite()) fail(name + ".bow_basis[" + std::to_string(i) + "] is not finite");
    }
    if (target.bow.empty()) fail(name + ".bow: no bow group (one initial bow per group is needed)");
    for (std::size_t g = 0; g < target.bow.size(); ++g) {
      if (!target.bow[g].allFinite()) fail(name + ".bow[" + std::to_string(g) + "] is not finite");
    }
    if (target.bow_group.empty() && target.bow.size() != 1) {
      fail(name + ".bow: " + std::to_string(target.bow.size()) + " groups' bows without a bow_group per point");
    }
    if (!target.bow_group.empty() && target.bow_group.size() != target.points.size()) {
      fail(name + ".bow_group: " + std::to_string(target.bow_group.size()) + " entries for " +
           std::to_string(target.points.size()) + " points (one per point, or none)");
    }
    for (std::size_t i = 0; i < target.bow_group.size(); ++i) {
      if (target.bow_group[i] < 0 || target.bow_group[i] >= target.num_bow_groups()) {
        fail(name + ".bow_group[" + std::to_string(i) + "] = " + std::to_string(target.bow_group[i]) +
             " is not a group in [0, " + std::to_string(target.num_bow_groups()) + ")");
      }
    }
    if (target.solve_bow && target.bow_basis.empty()) fail(name + ".solve_bow: a target without a bow_basis");
  }
  if (static_cast<int>(problem.T_rig_target.size()) != problem.num_views()) {
    fail("T_rig_target: " + std::to_string(problem.T_rig_target.size()) + " poses for " +
         std::to_string(problem.num_views()) + " views (one per frame and target)");
  }
  for (int v = 0; v < problem.num_views(); ++v) {
    if (problem.T_rig_target[v]) check_pose(*problem.T_rig_target[v], "T_rig_target[" + std::to_string(v) + "]");
  }
  if (!use.empty() && use.size() != problem.observations.size()) {
    fail("use: " + std::to_string(use.size()) + " flags for " + std::to_string(problem.observations.size()) +
         " observations");
  }
  std::set<std::tuple<int, int, int, int>> seen;
  for (std::size_t k = 0; k < problem.observations.size(); ++k) {
    const Observation& o = problem.observations[k];
    check_range("camera", k, o.camera, num_cameras, "one per camera");
    check_range("frame", k, o.frame, problem.num_frames, "one per frame");
    check_range("target", k, o.target, num_targets, "one per target");
    check_range("point", k, o.point, static_cast<int>(problem.targets[o.target].points.size()), "one per target point");
    if (!o.uv.allFinite()) fail("observation " + std::to_string(k) + ": the pixel is not finite");
    if (!seen.emplace(o.camera, o.frame, o.target, o.point).second) {
      fail("observation " + std::to_string(k) + ": camera " + std::to_string(o.camera) + " sees point " +
           std::to_string(o.point) + " of target " + std::to_string(o.target) + " twice in frame " +
           std::to_string(o.frame));
    }
    if ((use.empty() || use[k]) && !problem.T_rig_target[problem.view_of(o)]) {
      fail("observation " + std::to_string(k) + " is used, but its view (frame " + std::to_string(o.frame) +
           ", target " + std::to_string(o.target) + ") has no pose");
    }
  }
}

}  // namespace conica::calib::detail
