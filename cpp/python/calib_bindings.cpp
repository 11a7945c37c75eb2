// conica._core.solve_calibration — the Ceres solver of eq. 52
// (conica/calib/solve.hpp) over numpy arrays. Shapes are checked here and
// reported as ValueError; the solve runs without the GIL.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <glog/logging.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "conica/calib/solve.hpp"

namespace nb = nanobind;
using conica::calib::CalibrationResult;
using conica::calib::Observation;
using conica::calib::Pose;

namespace {

template <typename T>
using Array = nb::ndarray<const T, nb::c_contig, nb::device::cpu>;

std::string shape_of(const nb::ndarray<>& a) {
  std::string s = "(";
  for (size_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

/// Requires a.shape == shape, where -1 accepts any extent; returns shape(0).
template <typename T>
size_t require_shape(const Array<T>& a, std::vector<long> shape, const char* name, const char* expected) {
  bool ok = a.ndim() == shape.size();
  for (size_t i = 0; ok && i < shape.size(); ++i) ok = shape[i] < 0 || a.shape(i) == static_cast<size_t>(shape[i]);
  if (!ok) {
    throw nb::value_error(
        (std::string(name) + " must have shape " + expected + ", got " + shape_of(nb::ndarray<>(a))).c_str());
  }
  return a.shape(0);
}

/// A new numpy array of `shape` holding a copy of values.
template <typename T>
nb::object numpy_array(const std::vector<size_t>& shape, const T* values) {
  size_t n = 1;
  for (size_t d : shape) n *= d;
  T* data = new T[n];
  std::copy(values, values + n, data);
  nb::capsule owner(data, [](void* p) noexcept { delete[] static_cast<T*>(p); });
  return nb::cast(nb::ndarray<nb::numpy, T>(data, shape.size(), shape.data(), owner));
}

nb::dict to_dict(const CalibrationResult& r) {
  const size_t M = r.residuals.size(), F = r.poses.size(), N = r.params.size();
  std::vector<double> poses(7 * F), residuals(2 * M);
  for (size_t j = 0; j < F; ++j) {
    const Pose& p = r.poses[j];
    const double row[7] = {p.q_cam_board.w(), p.q_cam_board.x(), p.q_cam_board.y(), p.q_cam_board.z(),
                           p.t_cam_board[0], p.t_cam_board[1], p.t_cam_board[2]};
    std::copy(row, row + 7, poses.begin() + 7 * j);
  }
  for (size_t k = 0; k < M; ++k) {
    residuals[2 * k] = r.residuals[k][0];
    residuals[2 * k + 1] = r.residuals[k][1];
  }
  const std::unique_ptr<bool[]> valid(new bool[M]);
  std::copy(r.valid.begin(), r.valid.end(), valid.get());
  nb::dict d;
  d["params"] = numpy_array<double>({N}, r.params.data());
  d["poses"] = numpy_array<double>({F, 7}, poses.data());
  d["residuals"] = numpy_array<double>({M, 2}, residuals.data());
  d["valid"] = numpy_array<bool>({M}, valid.get());
  d["initial_cost"] = r.initial_cost;
  d["final_cost"] = r.final_cost;
  d["iterations"] = r.iterations;
  d["converged"] = r.converged;
  d["message"] = r.message;
  d["solve_s"] = r.solve_s;
  if (r.covariance) {
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c = *r.covariance;
    d["covariance"] = numpy_array<double>({N, N}, c.data());
  } else {
    d["covariance"] = nb::none();
  }
  d["covariance_message"] = r.covariance_message;
  return d;
}

nb::dict solve_calibration(const std::string& model, const Array<double>& params, const std::vector<std::string>& fixed,
                           const Array<double>& board_points, const Array<int32_t>& frame_index,
                           const Array<int32_t>& point_index, const Array<double>& uv, const Array<double>& poses,
                           const std::string& loss, double loss_scale_px, int max_iterations, bool fix_poses,
                           bool compute_covariance, int threads) {
  const size_t N = require_shape(params, {-1}, "params", "(N,)");
  const size_t P = require_shape(board_points, {-1, 3}, "board_points", "(P, 3)");
  const size_t M = require_shape(uv, {-1, 2}, "uv", "(M, 2)");
  require_shape(frame_index, {static_cast<long>(M)}, "frame_index", "(M,) with M the rows of uv");
  require_shape(point_index, {static_cast<long>(M)}, "point_index", "(M,) with M the rows of uv");
  const size_t F = require_shape(poses, {-1, 7}, "poses", "(F, 7) as qw qx qy qz tx ty tz");

  conica::calib::SolverOptions options;
  options.fixed = fixed;
  options.loss = conica::calib::parse_loss(loss);
  options.loss_scale_px = loss_scale_px;
  options.max_iterations = max_iterations;
  options.fix_poses = fix_poses;
  options.compute_covariance = compute_covariance;
  options.threads = threads;

  const std::vector<double> p(params.data(), params.data() + N);
  conica::calib::Target target;
  const double* X = board_points.data();
  for (size_t i = 0; i < P; ++i) target.points.emplace_back(X[3 * i], X[3 * i + 1], X[3 * i + 2]);
  std::vector<Observation> observations(M);
  for (size_t k = 0; k < M; ++k) {
    observations[k].frame = frame_index.data()[k];
    observations[k].point = point_index.data()[k];
    observations[k].uv = Eigen::Vector2d(uv.data()[2 * k], uv.data()[2 * k + 1]);
  }
  std::vector<Pose> initial(F);
  for (size_t j = 0; j < F; ++j) {
    const double* q = poses.data() + 7 * j;  // qw qx qy qz tx ty tz
    initial[j].q_cam_board = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    initial[j].t_cam_board = Eigen::Vector3d(q[4], q[5], q[6]);
  }
  CalibrationResult result;
  {
    nb::gil_scoped_release release;
    result = conica::calib::solve_calibration(model, p, target, observations, initial, options);
  }
  return to_dict(result);
}

}  // namespace

void bind_calibration(nb::module_& m) {
  // Ceres logs a warning through glog for every rejected step (an invalid
  // projection, by design) and for a rank-deficient covariance; the result
  // dict reports both, and Python users cannot configure glog: keep errors only.
  FLAGS_minloglevel = google::GLOG_ERROR;
  m.def("solve_calibration", &solve_calibration, nb::arg("model"), nb::arg("params"), nb::arg("fixed"),
        nb::arg("board_points"), nb::arg("frame_index"), nb::arg("point_index"), nb::arg("uv"), nb::arg("poses"),
        nb::arg("loss") = "huber", nb::arg("loss_scale_px") = 1.0, nb::arg("max_iterations") = 100,
        nb::arg("fix_poses") = false, nb::arg("compute_covariance") = true, nb::arg("threads") = 2,
        "Solves the paper's eq. 52 with Ceres: the intrinsics `params` (the model's order) and the\n"
        "board poses `poses` (F, 7) = T_cam_board as qw qx qy qz tx ty tz, from corners `uv` (M, 2)\n"
        "of board points board_points[point_index] seen in frames frame_index (int32, (M,)).\n"
        "Returns a dict: params (N,), poses (F, 7), residuals (M, 2) = projected - observed (NaN\n"
        "where invalid), valid (M,), initial_cost, final_cost (1/2 sum rho), iterations, converged,\n"
        "message (Ceres'), solve_s (ceres::Solve only), covariance ((N, N), zero rows/columns for\n"
        "fixed params, or None) and covariance_message. Raises ValueError for bad input.");
}
