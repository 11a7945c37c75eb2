#include "validate.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

namespace conica::calib::detail {
namespace {

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument(what); }

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : " ") + n;
  return out;
}

}  // namespace

void check_observations(const Target& target, const std::vector<Observation>& observations, int num_frames) {
  const int num_points = static_cast<int>(target.points.size());
  for (int i = 0; i < num_points; ++i) {
    if (!target.points[i].allFinite()) fail("board_points[" + std::to_string(i) + "] is not finite");
  }
  if (num_frames < 1) fail("poses: at least one frame is needed");
  std::vector<int> per_frame(num_frames, 0);
  std::set<std::tuple<int, int, int>> seen;
  for (std::size_t k = 0; k < observations.size(); ++k) {
    const Observation& o = observations[k];
    const std::string at = "observation " + std::to_string(k);
    if (o.camera != 0) fail(at + ": camera " + std::to_string(o.camera) + ", but only one camera (0) is supported");
    if (o.frame < 0 || o.frame >= num_frames) {
      fail("frame_index[" + std::to_string(k) + "] = " + std::to_string(o.frame) + " is outside [0, " +
           std::to_string(num_frames) + ") (one pose per frame)");
    }
    if (o.point < 0 || o.point >= num_points) {
      fail("point_index[" + std::to_string(k) + "] = " + std::to_string(o.point) + " is outside [0, " +
           std::to_string(num_points) + ") (one board point per id)");
    }
    if (!o.uv.allFinite()) fail("uv[" + std::to_string(k) + "] is not finite");
    if (!seen.emplace(o.camera, o.frame, o.point).second) {
      fail(at + ": frame " + std::to_string(o.frame) + " observes point " + std::to_string(o.point) + " twice");
    }
    ++per_frame[o.frame];
  }
  const auto empty = std::find(per_frame.begin(), per_frame.end(), 0);
  if (empty != per_frame.end()) {
    fail("frame " + std::to_string(empty - per_frame.begin()) +
         " has no observations (drop it and its pose, or give it corners)");
  }
}

void check_poses(const std::vector<Pose>& poses) {
  for (std::size_t j = 0; j < poses.size(); ++j) {
    const Pose& p = poses[j];
    if (!p.q_cam_board.coeffs().allFinite() || !p.t_cam_board.allFinite()) {
      fail("poses[" + std::to_string(j) + "] is not finite");
    }
    if (!(p.q_cam_board.norm() > 0.0)) fail("poses[" + std::to_string(j) + "]: the quaternion is zero");
  }
}

void check_options(const SolverOptions& options) {
  if (options.loss != Loss::kNone && !(options.loss_scale_px > 0.0 && std::isfinite(options.loss_scale_px))) {
    std::ostringstream s;
    s << "loss_scale_px must be a finite number > 0, got " << options.loss_scale_px;
    fail(s.str());
  }
  if (options.max_iterations < 0) fail("max_iterations must be >= 0, got " + std::to_string(options.max_iterations));
  if (options.threads < 1) fail("threads must be >= 1, got " + std::to_string(options.threads));
}

std::vector<int> fixed_indices(const std::vector<std::string>& fixed, const std::vector<std::string>& param_names,
                               const std::string& model) {
  std::set<int> out;
  for (const auto& name : fixed) {
    const auto it = std::find(param_names.begin(), param_names.end(), name);
    if (it == param_names.end()) {
      fail("fixed: '" + name + "' is not a parameter of " + model + " (parameters: " + join(param_names) + ")");
    }
    out.insert(static_cast<int>(it - param_names.begin()));
  }
  return {out.begin(), out.end()};
}

void check_bounds(const std::vector<double>& params, const std::vector<std::string>& param_names,
                  const std::vector<double>& lower, const std::vector<double>& upper, const std::string& model) {
  for (std::size_t i = 0; i < params.size(); ++i) {
    if (!(params[i] >= lower[i] && params[i] <= upper[i])) {
      std::ostringstream s;
      s.precision(17);
      s << model << ": initial " << param_names[i] << " = " << params[i] << " is outside its bounds [" << lower[i]
        << ", " << upper[i] << "]";
      fail(s.str());
    }
  }
}

}  // namespace conica::calib::detail
