// conica._core.solve and conica._core.robust_fit — the calibration solver
// (conica/calib/solve.hpp) over numpy arrays. Cameras cross as the typed
// model objects of this module (the same boundary as rectify_maps), poses as
// (..., 7) rows qw qx qy qz tx ty tz (conica/transforms.hpp). The solve runs
// without the GIL.
#include <glog/logging.h>
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "conica/calib/solve.hpp"

namespace nb = nanobind;
namespace calib = conica::calib;
using conica::AnyCamera;
using conica::Pose;

namespace {

template <int Cols>
using Rows = nb::ndarray<const double, nb::shape<-1, Cols>, nb::c_contig, nb::device::cpu>;
using ObservationKeys = nb::ndarray<const std::int32_t, nb::shape<-1, 4>, nb::c_contig, nb::device::cpu>;
using Flags = nb::ndarray<const bool, nb::shape<-1>, nb::c_contig, nb::device::cpu>;
using BowBasisRows = nb::ndarray<const double, nb::shape<-1, 3, calib::kBowSize>, nb::c_contig, nb::device::cpu>;
using BowGroups = nb::ndarray<const int32_t, nb::shape<-1>, nb::c_contig, nb::device::cpu>;

/// The registered model object `obj` (an instance of one of this module's model classes).
AnyCamera<double> any_camera(nb::handle obj) {
  std::optional<AnyCamera<double>> out;
  conica::Models::for_each([&](auto entry) {
    using Camera = typename decltype(entry)::template Model<double>;
    Camera* c = nullptr;
    if (!out && nb::try_cast<Camera*>(obj, c) && c) out = AnyCamera<double>(*c);
  });
  if (!out) throw nb::type_error("cameras: expected camera model objects of conica._core");
  return *out;
}

Pose pose_row(const double* row) { return Eigen::Map<const Pose>(row); }

/// A new numpy array of `shape` holding a copy of `values`.
template <typename T>
nb::object numpy_array(const std::vector<size_t>& shape, const std::vector<T>& values) {
  T* data = new T[values.size()];
  std::copy(values.begin(), values.end(), data);
  nb::capsule owner(data, [](void* p) noexcept { delete[] static_cast<T*>(p); });
  return nb::cast(nb::ndarray<nb::numpy, T>(data, shape.size(), shape.data(), owner));
}

nb::object pose_rows(const std::vector<std::optional<Pose>>& poses) {
  std::vector<double> v;
  for (const auto& p : poses) {
    for (int i = 0; i < conica::kPoseSize; ++i) v.push_back(p ? (*p)[i] : std::nan(""));
  }
  return numpy_array<double>({poses.size(), static_cast<size_t>(conica::kPoseSize)}, v);
}

calib::Problem make_problem(const nb::list& cameras, const std::vector<std::vector<std::string>>& fixed,
                            const Rows<7>& T_cam_rig, const std::vector<Rows<3>>& targets, int num_frames,
                            const ObservationKeys& keys, const Rows<2>& uv, const Rows<7>& T_rig_target,
                            const std::vector<BowBasisRows>& bow_basis, const std::vector<BowGroups>& bow_group,
                            const std::optional<Rows<2>>& bow, bool solve_bow) {
  const size_t C = cameras.size(), M = keys.shape(0);
  if (fixed.size() != C || T_cam_rig.shape(0) != C) {
    throw nb::value_error("cameras, fixed and T_cam_rig must have one entry per camera");
  }
  if (uv.shape(0) != M) throw nb::value_error("uv must have one row per observation key");
  calib::Problem p;
  for (size_t c = 0; c < C; ++c)
    p.cameras.push_back({any_camera(cameras[c]), fixed[c], pose_row(T_cam_rig.data() + 7 * c)});
  if (!bow_basis.empty() && bow_basis.size() != targets.size()) {
    throw nb::value_error("bow_basis must have one entry per target, or none");
  }
  if (!bow_group.empty() && bow_group.size() != targets.size()) {
    throw nb::value_error("bow_group must have one entry per target, or none");
  }
  size_t next_bow = 0;  // the row of bow holding the next group's initial bow
  for (size_t t = 0; t < targets.size(); ++t) {
    calib::Target target;
    for (size_t i = 0; i < targets[t].shape(0); ++i)
      target.points.emplace_back(targets[t](i, 0), targets[t](i, 1), targets[t](i, 2));
    if (!bow_basis.empty() && bow_basis[t].shape(0) > 0) {
      for (size_t i = 0; i < bow_basis[t].shape(0); ++i) {
        target.bow_basis.push_back(Eigen::Map<const Eigen::Matrix<double, 3, calib::kBowSize, Eigen::RowMajor>>(
            bow_basis[t].data() + 3 * calib::kBowSize * i));
      }
      target.solve_bow = solve_bow;
    }
    if (!bow_group.empty() && bow_group[t].shape(0) > 0) {
      target.bow_group.assign(bow_group[t].data(), bow_group[t].data() + bow_group[t].shape(0));
      const int groups = 1 + *std::max_element(target.bow_group.begin(), target.bow_group.end());
      target.bow.assign(std::max(groups, 1), calib::Bow::Zero());  // a negative group fails validation
    }
    if (bow) {
      if (bow->shape(0) < next_bow + target.bow.size()) {
        throw nb::value_error("bow must have one row per bow group (targets in order, then their groups)");
      }
      for (calib::Bow& b : target.bow) {
        b = calib::Bow((*bow)(next_bow, 0), (*bow)(next_bow, 1));
        ++next_bow;
      }
    }
    p.targets.push_back(std::move(target));
  }
  if (bow && bow->shape(0) != next_bow) {
    throw nb::value_error("bow must have one row per bow group (targets in order, then their groups)");
  }
  p.num_frames = num_frames;
  if (T_rig_target.shape(0) != static_cast<size_t>(p.num_views())) {
    throw nb::value_error("T_rig_target must have one row per frame and target (frame * targets + target)");
  }
  for (size_t k = 0; k < M; ++k) {
    p.observations.push_back({keys(k, 0), keys(k, 1), keys(k, 2), keys(k, 3), Eigen::Vector2d(uv(k, 0), uv(k, 1))});
  }
  for (size_t v = 0; v < T_rig_target.shape(0); ++v) {
    const double* row = T_rig_target.data() + 7 * v;
    p.T_rig_target.push_back(std::isnan(row[0]) ? std::nullopt : std::optional<Pose>(pose_row(row)));
  }
  return p;
}

std::vector<bool> flags(const std::optional<Flags>& f) {
  return f ? std::vector<bool>(f->data(), f->data() + f->shape(0)) : std::vector<bool>{};
}

calib::SolveOptions solve_options(const std::string& loss, double loss_scale_px, int max_iterations,
                                  bool compute_covariance, int threads) {
  calib::SolveOptions o;
  o.loss = calib::parse_loss(loss);
  o.loss_scale_px = loss_scale_px;
  o.max_iterations = max_iterations;
  o.compute_covariance = compute_covariance;
  o.threads = threads;
  return o;
}

/// d[key]: per camera an (N, N) array or None; d[key + "_message"]: why not, or "ok".
void put_covariances(nb::dict& d, const char* key, const std::vector<calib::Covariance>& covariances) {
  nb::list matrices, messages;
  for (const auto& c : covariances) {
    if (c.matrix) {
      const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> m = *c.matrix;
      matrices.append(numpy_array<double>({static_cast<size_t>(m.rows()), static_cast<size_t>(m.cols())},
                                          std::vector<double>(m.data(), m.data() + m.size())));
    } else {
      matrices.append(nb::none());
    }
    messages.append(c.message);
  }
  d[key] = matrices;
  d[(std::string(key) + "_message").c_str()] = messages;
}

nb::dict to_dict(const calib::Solution& s) {
  nb::dict d;
  nb::list cameras;
  for (const auto& c : s.cameras) cameras.append(std::visit([](const auto& cam) { return nb::cast(cam); }, c));
  std::vector<double> rig, residuals;
  for (const Pose& p : s.T_cam_rig) rig.insert(rig.end(), p.data(), p.data() + conica::kPoseSize);
  for (const auto& r : s.residuals) residuals.insert(residuals.end(), {r[0], r[1]});
  d["cameras"] = cameras;
  d["T_cam_rig"] = numpy_array<double>({s.T_cam_rig.size(), 7}, rig);
  d["T_rig_target"] = pose_rows(s.T_rig_target);
  d["residuals"] = numpy_array<double>({s.residuals.size(), 2}, residuals);
  put_covariances(d, "covariance", s.covariance);
  put_covariances(d, "extrinsics_covariance", s.extrinsics_covariance);
  // The bows of every target's groups in one table, targets in order.
  std::vector<double> bows;
  std::vector<calib::Covariance> bow_covariances;
  for (std::size_t t = 0; t < s.bow.size(); ++t) {
    for (const auto& b : s.bow[t]) bows.insert(bows.end(), b.data(), b.data() + calib::kBowSize);
    bow_covariances.insert(bow_covariances.end(), s.bow_covariance[t].begin(), s.bow_covariance[t].end());
  }
  d["bow"] = numpy_array<double>({bows.size() / calib::kBowSize, static_cast<size_t>(calib::kBowSize)}, bows);
  put_covariances(d, "bow_covariance", bow_covariances);
  d["initial_cost"] = s.initial_cost;
  d["final_cost"] = s.final_cost;
  d["iterations"] = s.iterations;
  d["converged"] = s.converged;
  d["message"] = s.message;
  d["solve_s"] = s.solve_s;
  return d;
}

#define CONICA_PROBLEM_ARGS                                                                              \
  nb::arg("cameras"), nb::arg("fixed"), nb::arg("T_cam_rig"), nb::arg("targets"), nb::arg("num_frames"), \
      nb::arg("keys"), nb::arg("uv"), nb::arg("T_rig_target")
#define CONICA_SOLVE_ARGS                                                                                           \
  nb::arg("loss") = "huber", nb::arg("loss_scale_px") = 1.0, nb::arg("max_iterations") = 100,                       \
  nb::arg("compute_covariance") = true, nb::arg("threads") = 1, nb::arg("bow_basis") = std::vector<BowBasisRows>{}, \
  nb::arg("bow_group") = std::vector<BowGroups>{}, nb::arg("bow") = nb::none(), nb::arg("solve_bow") = true

}  // namespace

void bind_calibration(nb::module_& m) {
  // Ceres logs a warning through glog for every rejected step (an invalid
  // projection, by design) and for a rank-deficient covariance; the result
  // reports both, and Python users cannot configure glog: keep errors only.
  FLAGS_minloglevel = google::GLOG_ERROR;
  nb::exception<calib::CalibrationFailure>(m, "CalibrationFailure", PyExc_ValueError);

  m.def(
      "solve",
      [](const nb::list& cameras, const std::vector<std::vector<std::string>>& fixed, const Rows<7>& T_cam_rig,
         const std::vector<Rows<3>>& targets, int num_frames, const ObservationKeys& keys, const Rows<2>& uv,
         const Rows<7>& T_rig_target, const std::optional<Flags>& use, const std::string& loss, double loss_scale_px,
         int max_iterations, bool compute_covariance, int threads, const std::vector<BowBasisRows>& bow_basis,
         const std::vector<BowGroups>& bow_group, const std::optional<Rows<2>>& bow, bool solve_bow) {
        const calib::Problem p = make_problem(cameras, fixed, T_cam_rig, targets, num_frames, keys, uv, T_rig_target,
                                              bow_basis, bow_group, bow, solve_bow);
        const calib::SolveOptions o = solve_options(loss, loss_scale_px, max_iterations, compute_covariance, threads);
        const std::vector<bool> u = flags(use);
        calib::Solution s;
        {
          nb::gil_scoped_release release;
          s = calib::solve(p, o, u);
        }
        return to_dict(s);
      },
      CONICA_PROBLEM_ARGS, nb::arg("use") = nb::none(), CONICA_SOLVE_ARGS,
      "One Ceres solve of eq. 52 (conica/calib/solve.hpp). cameras: model objects; fixed: per camera\n"
      "the names held fixed; T_cam_rig (C, 7); targets: (P, 3) arrays; keys (M, 4) int32 = camera,\n"
      "frame, target, point; uv (M, 2); T_rig_target (num_frames * len(targets), 7), NaN rows for\n"
      "unknown views; use (M,) bool or None; bow_basis: per target a (P, 3, 2) array B (point i moves\n"
      "by B[i] @ bow, problem.hpp; its bow is then solved, or held with solve_bow=False) or a\n"
      "(0, 3, 2) array (a rigid target), or [] for all rigid; bow_group: per target a (P,) int32 array\n"
      "(point i bows with group bow_group[i], one group per board of a multi-board target) or a (0,)\n"
      "array (one group), or [] for one group each; bow (G, 2) the initial bows of every target's\n"
      "groups, targets in order (G = T for one group each; default 0).\n"
      "Poses are qw qx qy qz tx ty tz. Returns a dict:\n"
      "cameras, T_cam_rig, T_rig_target (NaN rows where unknown), residuals (M, 2) = projected -\n"
      "observed (NaN where invalid or unposed), covariance (per camera (N, N) or None),\n"
      "covariance_message, extrinsics_covariance (per camera the 6 x 6 of T_cam_rig in its tangent\n"
      "space, rotation vector on the left then translation; None for camera 0) and its _message,\n"
      "bow (G, 2) per bow group as the argument bow, bow_covariance (per group (2, 2) or None) and\n"
      "its _message,\n"
      "initial_cost, final_cost, iterations, converged, message, solve_s.");

  m.def(
      "robust_fit",
      [](const nb::list& cameras, const std::vector<std::vector<std::string>>& fixed, const Rows<7>& T_cam_rig,
         const std::vector<Rows<3>>& targets, int num_frames, const ObservationKeys& keys, const Rows<2>& uv,
         const Rows<7>& T_rig_target, const std::optional<Flags>& inliers, const std::string& loss,
         double loss_scale_px, int max_iterations, bool compute_covariance, int threads,
         const std::vector<BowBasisRows>& bow_basis, const std::vector<BowGroups>& bow_group,
         const std::optional<Rows<2>>& bow, bool solve_bow) {
        const calib::Problem p = make_problem(cameras, fixed, T_cam_rig, targets, num_frames, keys, uv, T_rig_target,
                                              bow_basis, bow_group, bow, solve_bow);
        calib::RobustOptions o;
        o.solve = solve_options(loss, loss_scale_px, max_iterations, compute_covariance, threads);
        const std::vector<bool> start = flags(inliers);
        calib::RobustFit fit;
        {
          nb::gil_scoped_release release;
          fit = calib::robust_fit(p, o, start);
        }
        nb::dict d = to_dict(fit.solution);
        std::vector<std::uint8_t> status;
        for (auto s : fit.status) status.push_back(static_cast<std::uint8_t>(s));
        d["status"] = numpy_array<std::uint8_t>({status.size()}, status);
        d["view_rejected"] = nb::cast(fit.view_rejected);
        d["threshold_px"] = nb::cast(fit.threshold_px);
        d["rounds"] = fit.rounds;
        d["solve_s"] = fit.solve_s;
        return d;
      },
      CONICA_PROBLEM_ARGS, nb::arg("inliers") = nb::none(), CONICA_SOLVE_ARGS,
      "The robust fit of conica/calib/solve.hpp: outlier rounds, view rejection, a last solve without\n"
      "the loss and its covariance. Arguments as solve(); inliers (M,) bool or None is the starting\n"
      "classification. Returns solve()'s dict (solve_s over every round) with status (M,) uint8\n"
      "(0 inlier, 1 outlier, 2 invalid, 3 view rejected), view_rejected (per view, why; '' where\n"
      "used), threshold_px (per camera) and rounds. Raises CalibrationFailure (a ValueError) when\n"
      "fewer than 3 views can be fitted, ValueError for bad input.");
}
