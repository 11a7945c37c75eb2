// cpp/tests/calib/synthetic_views.hpp — calibration data with known truth,
// made with the model core (no images): a 9 x 6 board of 25 mm squares seen
// from seeded poses that keep every corner valid and inside the image, its
// corners projected through the true camera, optionally with Gaussian noise.
#pragma once

#include <Eigen/Geometry>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "conica/calib/pose.hpp"
#include "conica/calib/problem.hpp"
#include "conica/conica.hpp"

namespace conica_calib_test {

using conica::calib::Observation;
using conica::calib::Pose;
using conica::calib::Target;

inline constexpr int kBoardCols = 9, kBoardRows = 6;
inline constexpr double kSquare = 0.025;  // metres

inline Target checkerboard() {
  Target t;
  for (int r = 0; r < kBoardRows; ++r) {
    for (int c = 0; c < kBoardCols; ++c) t.points.emplace_back(c * kSquare, r * kSquare, 0.0);
  }
  return t;
}

struct SyntheticViews {
  Target target;
  std::vector<Pose> poses;  ///< the true T_cam_board
  std::vector<Observation> observations;
};

/// True observations of the board from `num_frames` poses. Each pose puts the
/// board centre on the ray of a random pixel, at a distance where the board
/// spans about a third of the image width, tilted up to 45 degrees; a pose is
/// kept only if every corner projects validly, 10 px inside the image.
template <typename Camera>
SyntheticViews make_views(const Camera& camera, int width, int height, int num_frames, unsigned seed,
                          double noise_px = 0.0) {
  constexpr double kMarginPx = 10.0, kMaxTiltRad = 0.785, kPi = 3.14159265358979323846;
  SyntheticViews views;
  views.target = checkerboard();
  const Eigen::Vector3d centre((kBoardCols - 1) * kSquare / 2, (kBoardRows - 1) * kSquare / 2, 0.0);
  const double focal = camera.params()[0];
  const double distance = focal * (kBoardCols - 1) * kSquare / (width / 3.0);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int attempt = 0; static_cast<int>(views.poses.size()) < num_frames; ++attempt) {
    if (attempt > 1000 * num_frames) throw std::runtime_error("make_views: no usable pose found");
    const Eigen::Vector2d pixel(kMarginPx + unit(rng) * (width - 2 * kMarginPx),
                                kMarginPx + unit(rng) * (height - 2 * kMarginPx));
    Eigen::Vector3d ray;
    if (!camera.unproject(pixel, ray)) continue;
    const Eigen::Vector3d axis = Eigen::Vector3d(unit(rng) - 0.5, unit(rng) - 0.5, 0.0).normalized();
    const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), ray) *
                                 Eigen::Quaterniond(Eigen::AngleAxisd(kMaxTiltRad * unit(rng), axis)) *
                                 Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 6 * (unit(rng) - 0.5), Eigen::Vector3d::UnitZ()));
    Pose pose;
    pose.q_cam_board = q;
    pose.t_cam_board = distance * (0.8 + 0.5 * unit(rng)) * ray - q * centre;
    std::vector<Observation> seen;
    for (int i = 0; i < static_cast<int>(views.target.points.size()); ++i) {
      Eigen::Vector2d uv;
      const bool inside = camera.project(q * views.target.points[i] + pose.t_cam_board, uv) &&
                          uv.x() >= kMarginPx && uv.x() <= width - 1 - kMarginPx && uv.y() >= kMarginPx &&
                          uv.y() <= height - 1 - kMarginPx;
      if (!inside) break;
      seen.push_back({0, static_cast<int>(views.poses.size()), i, uv});
    }
    if (seen.size() != views.target.points.size()) continue;
    for (Observation& o : seen) o.uv += noise_px * Eigen::Vector2d(noise(rng), noise(rng));
    views.observations.insert(views.observations.end(), seen.begin(), seen.end());
    views.poses.push_back(pose);
  }
  return views;
}

/// The poses moved by about 1 cm and 1 degree: a start for the solver.
inline std::vector<Pose> perturbed(const std::vector<Pose>& poses, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Pose> out = poses;
  for (Pose& p : out) {
    const Eigen::Vector3d w(n(rng), n(rng), n(rng));
    p.q_cam_board = Eigen::Quaterniond(Eigen::AngleAxisd(0.017, w.normalized())) * p.q_cam_board;
    p.t_cam_board += 0.01 * Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
  }
  return out;
}

}  // namespace conica_calib_test
