// cpp/tests/calib/calib_test_support.hpp — what the solver tests share: the
// typed-test list from the registry, a model rebound to another scalar, and
// the calibration problem of synthetic views.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "../typed_models.hpp"
#include "conica/calib/problem.hpp"
#include "conica/calib/solve.hpp"
#include "conica/conica.hpp"
#include "conica/transforms.hpp"
#include "synthetic_views.hpp"

namespace conica_calib_test {

using conica_test::ModelTypes;

using conica_test::ModelName;

using conica::WithScalar;

template <typename Camera>
typename Camera::Params to_params(const std::vector<double>& v) {
  typename Camera::Params p;
  for (int i = 0; i < Camera::kNumParams; ++i) p[i] = typename Camera::Scalar(v[i]);
  return p;
}

template <typename Camera>
Camera typed_camera(const std::vector<double>& v) {
  return Camera(to_params<Camera>(v));
}

/// A camera's intrinsics, its model's order.
inline std::vector<double> params_of(const conica::AnyCamera<double>& camera) {
  return std::visit(
      [](const auto& c) { return std::vector<double>(c.params().data(), c.params().data() + c.params().size()); },
      camera);
}

/// One camera (the rig frame) and one target, a view per frame starting at
/// `start` (T_cam_board per frame).
/// Expects each of `got`'s parameters within `rel_tolerance` of `truth`'s
/// (relative; absolute where the truth is 0), a failure naming `which` and
/// the parameter.
template <typename Camera>
void expect_params_near(const conica::AnyCamera<double>& got, const std::vector<double>& truth, double rel_tolerance,
                        const std::string& which = "") {
  const std::vector<double> params = params_of(got);
  for (int i = 0; i < Camera::kNumParams; ++i) {
    EXPECT_NEAR(params[i], truth[i], truth[i] == 0 ? rel_tolerance : rel_tolerance * std::abs(truth[i]))
        << which << Camera::kParamNames[i];
  }
}

inline conica::calib::Problem single_camera_problem(const conica::AnyCamera<double>& camera,
                                                    const std::vector<std::string>& fixed, const SyntheticViews& views,
                                                    const std::vector<Pose>& start) {
  conica::calib::Problem p;
  p.cameras.push_back({camera, fixed, conica::identity_pose()});
  p.targets = {views.target};
  p.num_frames = static_cast<int>(start.size());
  p.observations = views.observations;
  p.T_rig_target.assign(start.begin(), start.end());
  return p;
}

/// The angle between two poses' rotations, radians.
inline double rotation_distance(const Pose& a, const Pose& b) {
  return conica::pose_rotation(a).angularDistance(conica::pose_rotation(b));
}

/// The RMS of the residual components of a solution (every observation).
inline double rms(const conica::calib::Solution& s) {
  double sum = 0;
  for (const auto& e : s.residuals) sum += e.squaredNorm();
  return std::sqrt(sum / (2.0 * s.residuals.size()));
}

}  // namespace conica_calib_test
