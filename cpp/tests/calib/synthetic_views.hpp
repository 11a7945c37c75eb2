// cpp/tests/calib/synthetic_views.hpp — calibration data with known truth,
// made with the model core (no images): a 9 x 6 board of 25 mm squares seen
// from seeded poses that keep every corner valid and inside the image, its
// corners projected through the true camera, optionally with Gaussian noise;
// and the same for a rig of cameras and several targets.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <optional>
#include <random>
#include <stdexcept>
#include <variant>
#include <vector>

#include "conica/calib/problem.hpp"
#include "conica/conica.hpp"
#include "conica/transforms.hpp"

namespace conica_calib_test {

using conica::Pose;
using conica::calib::Observation;
using conica::calib::Target;

inline constexpr int kBoardCols = 9, kBoardRows = 6;
inline constexpr double kSquare = 0.025;  // metres

/// A planar grid of cols x rows corners, `square` apart, row-major ids.
inline Target checkerboard(int cols = kBoardCols, int rows = kBoardRows, double square = kSquare) {
  Target t;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) t.points.emplace_back(c * square, r * square, 0.0);
  }
  return t;
}

/// mrcal's calobject_warp basis of a planar board: e_z [1 - xr^2, 1 - yr^2],
/// xr and yr the point's position across the board's extent, in [-1, 1].
inline std::vector<conica::calib::BowBasis> parabolic_basis(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d lo = points.front(), hi = lo;
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  std::vector<conica::calib::BowBasis> basis;
  for (const auto& p : points) {
    const double xr = (2 * p.x() - lo.x() - hi.x()) / (hi.x() - lo.x());
    const double yr = (2 * p.y() - lo.y() - hi.y()) / (hi.y() - lo.y());
    conica::calib::BowBasis B = conica::calib::BowBasis::Zero();
    B(2, 0) = 1 - xr * xr;
    B(2, 1) = 1 - yr * yr;
    basis.push_back(B);
  }
  return basis;
}

/// A cube corner of three cols x rows boards, `square` apart, in the planes
/// z = 0, y = 0 and x = 0 of the cube's frame (board k's point (x, y, 0) at
/// R_k (x, y, 0), R_0 = I, R_1 = Rx(90 deg), R_2 = Ry(-90 deg)), the cube turned
/// so that its inner diagonal -(1, 1, 1) is the target's +z (the camera sees
/// all three faces). bow_basis: each board's parabolic basis over its own
/// span along its own normal, R e_z [1 - xr^2, 1 - yr^2]; bow_group: the
/// board of each point; three bow groups.
inline Target cube_corner(int cols = 5, int rows = 4, double square = 0.04) {
  const double kHalfPi = 1.57079632679489661923;
  const Eigen::Quaterniond turn =
      Eigen::Quaterniond::FromTwoVectors(-Eigen::Vector3d::Ones(), Eigen::Vector3d::UnitZ());
  const Eigen::Matrix3d R[3] = {Eigen::Matrix3d::Identity(),
                                Eigen::AngleAxisd(kHalfPi, Eigen::Vector3d::UnitX()).toRotationMatrix(),
                                Eigen::AngleAxisd(-kHalfPi, Eigen::Vector3d::UnitY()).toRotationMatrix()};
  const Target board = checkerboard(cols, rows, square);
  const std::vector<conica::calib::BowBasis> basis = parabolic_basis(board.points);
  Target t;
  for (int k = 0; k < 3; ++k) {
    // One square off the cube's edges, so that the boards do not share corners.
    const Eigen::Vector3d offset(square, square, 0.0);
    for (std::size_t i = 0; i < board.points.size(); ++i) {
      t.points.push_back(turn * (R[k] * (board.points[i] + offset)));
      t.bow_basis.push_back(turn.toRotationMatrix() * R[k] * basis[i]);
      t.bow_group.push_back(k);
    }
  }
  t.bow.assign(3, conica::calib::Bow::Zero());
  return t;
}

/// One seeded attempt at a pose T_cam_target: the target's centre on the ray
/// of a random pixel, at a distance where the target spans about a third of
/// the image width, tilted up to 45 degrees and turned up to +-15 degrees
/// about its normal. None where the pixel does not unproject.
template <typename Camera>
std::optional<Pose> board_pose_attempt(const Camera& camera, int width, int height, const Target& target,
                                       std::mt19937& rng) {
  constexpr double kMarginPx = 10.0, kMaxTiltRad = 0.785, kPi = 3.14159265358979323846;
  Eigen::Vector3d lo = target.points.front(), hi = lo;
  for (const auto& p : target.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3d centre = (hi + lo) / 2;
  const double focal = camera.params()[0];
  const double distance = focal * (hi.x() - lo.x()) / (width / 3.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector2d pixel(kMarginPx + unit(rng) * (width - 2 * kMarginPx),
                              kMarginPx + unit(rng) * (height - 2 * kMarginPx));
  Eigen::Vector3d ray;
  if (!camera.unproject(pixel, ray)) return std::nullopt;
  const Eigen::Vector3d axis = Eigen::Vector3d(unit(rng) - 0.5, unit(rng) - 0.5, 0.0).normalized();
  const Eigen::Quaterniond q =
      (Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), ray) *
       Eigen::Quaterniond(Eigen::AngleAxisd(kMaxTiltRad * unit(rng), axis)) *
       Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 6 * (unit(rng) - 0.5), Eigen::Vector3d::UnitZ())))
          .normalized();
  return conica::make_pose(q, distance * (0.8 + 0.5 * unit(rng)) * ray - q * centre);
}

/// The observations of every point of `target` at T_cam_target by `camera`
/// (index camera_index) in `frame`, or none unless every point projects
/// validly, 10 px inside the image.
template <typename Camera>
std::optional<std::vector<Observation>> observe(const Camera& camera, int width, int height, const Pose& T_cam_target,
                                                const Target& target, int camera_index, int frame, int target_index) {
  constexpr double kMarginPx = 10.0;
  std::vector<Observation> seen;
  for (int i = 0; i < static_cast<int>(target.points.size()); ++i) {
    Eigen::Vector2d uv;
    const bool inside = camera.project(conica::transform_point(T_cam_target, target.points[i]), uv) &&
                        uv.x() >= kMarginPx && uv.x() <= width - 1 - kMarginPx && uv.y() >= kMarginPx &&
                        uv.y() <= height - 1 - kMarginPx;
    if (!inside) return std::nullopt;
    seen.push_back({camera_index, frame, target_index, i, uv});
  }
  return seen;
}

struct SyntheticViews {
  Target target;
  std::vector<Pose> poses;  ///< the true T_cam_board
  std::vector<Observation> observations;
};

/// True observations of the board (or `target`) from `num_frames` poses (board_pose_attempt);
/// a pose is kept only if every corner is observed (observe).
template <typename Camera>
SyntheticViews make_views(const Camera& camera, int width, int height, int num_frames, unsigned seed,
                          double noise_px = 0.0, const Target& target = checkerboard()) {
  SyntheticViews views;
  views.target = target;
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int attempt = 0; static_cast<int>(views.poses.size()) < num_frames; ++attempt) {
    if (attempt > 1000 * num_frames) throw std::runtime_error("make_views: no usable pose found");
    const std::optional<Pose> pose = board_pose_attempt(camera, width, height, views.target, rng);
    if (!pose) continue;
    std::optional<std::vector<Observation>> seen =
        observe(camera, width, height, *pose, views.target, 0, static_cast<int>(views.poses.size()), 0);
    if (!seen) continue;
    for (Observation& o : *seen) o.uv += noise_px * Eigen::Vector2d(noise(rng), noise(rng));
    views.observations.insert(views.observations.end(), seen->begin(), seen->end());
    views.poses.push_back(*pose);
  }
  return views;
}

/// The pose moved by `angle_rad` about a random axis and by `shift` in a
/// random direction, drawn from `n` (a standard normal distribution on `rng`).
inline Pose perturbed(const Pose& p, std::mt19937& rng, std::normal_distribution<double>& n, double angle_rad = 0.017,
                      double shift = 0.01) {
  const Eigen::Vector3d w(n(rng), n(rng), n(rng));
  const Eigen::Quaterniond q =
      Eigen::Quaterniond(Eigen::AngleAxisd(angle_rad, w.normalized())) * conica::pose_rotation(p);
  return conica::make_pose(q,
                           conica::pose_translation(p) + shift * Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized());
}

/// The poses moved by about 1 cm and 1 degree: a start for the solver.
inline std::vector<Pose> perturbed(const std::vector<Pose>& poses, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Pose> out;
  for (const Pose& p : poses) out.push_back(perturbed(p, rng, n));
  return out;
}

// ---- rigs and several targets ----

/// One camera of a synthetic rig: the true model, its image size and T_cam_rig.
struct RigCamera {
  conica::AnyCamera<double> camera;
  int width = 0, height = 0;
  Pose T_cam_rig = conica::identity_pose();
};

struct RigViews {
  std::vector<Target> targets;
  int num_frames = 0;
  std::vector<std::optional<Pose>> T_rig_target;  ///< the truth, per view (frame * targets + target)
  std::vector<Observation> observations;
};

/// Every target in every frame, posed for camera (frame + target) % cameras
/// (the view's "primary" camera, which always sees the whole target) as
/// make_views does, T_rig_target = T_rig_cam T_cam_target; every other
/// camera observes the view too where it sees all of the target.
inline RigViews make_rig_views(const std::vector<RigCamera>& cameras, const std::vector<Target>& targets,
                               int num_frames, unsigned seed, double noise_px = 0.0) {
  RigViews views;
  views.targets = targets;
  views.num_frames = num_frames;
  const int T = static_cast<int>(targets.size()), C = static_cast<int>(cameras.size());
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int f = 0; f < num_frames; ++f) {
    for (int t = 0; t < T; ++t) {
      const int primary = (f + t) % C;
      const RigCamera& pc = cameras[primary];
      for (int attempt = 0;; ++attempt) {
        if (attempt > 1000) throw std::runtime_error("make_rig_views: no usable pose found");
        const std::optional<Pose> T_cam_target = std::visit(
            [&](const auto& camera) { return board_pose_attempt(camera, pc.width, pc.height, targets[t], rng); },
            pc.camera);
        if (!T_cam_target) continue;
        const Pose T_rig_target = conica::compose(conica::inverse(pc.T_cam_rig), *T_cam_target);
        std::vector<std::optional<std::vector<Observation>>> seen(C);
        for (int c = 0; c < C; ++c) {
          const Pose T_c_target = conica::compose(cameras[c].T_cam_rig, T_rig_target);
          seen[c] = std::visit(
              [&](const auto& camera) {
                return observe(camera, cameras[c].width, cameras[c].height, T_c_target, targets[t], c, f, t);
              },
              cameras[c].camera);
        }
        if (!seen[primary]) continue;
        for (int c = 0; c < C; ++c) {
          if (!seen[c]) continue;
          for (Observation& o : *seen[c]) {
            o.uv += noise_px * Eigen::Vector2d(noise(rng), noise(rng));
            views.observations.push_back(o);
          }
        }
        views.T_rig_target.push_back(T_rig_target);
        break;
      }
    }
  }
  return views;
}

}  // namespace conica_calib_test
