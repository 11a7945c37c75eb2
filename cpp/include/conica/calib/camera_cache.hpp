// conica/calib/camera_cache.hpp — the camera of a parameter vector, built
// once per thread and parameter values rather than once per corner.
//
// Ceres evaluates every corner's residual block at the same intrinsics, and
// building a camera is not free for every model: the distortion models find
// the fold of their radial mapping in the constructor (kb4 ~5 us, pinhole and
// ucmd ~40 us, against ~3 ns for eucm, measured on the development machine). A camera
// depends only on its parameter values, so a cache keyed by the values is
// exact; it is thread-local because Ceres evaluates blocks on several threads.
#pragma once

#include <Eigen/Core>
#include <optional>

namespace conica::calib {

/// The camera of params[0 .. kNumParams), or nullptr where they are outside
/// the model's domain (Camera::params_valid). Valid until the next call on
/// the same thread.
template <typename Camera>
const Camera* cached_camera(const double* params) {
  struct Entry {
    typename Camera::Params key;
    std::optional<Camera> camera;  // empty: key is outside the domain
  };
  thread_local std::optional<Entry> last;
  const Eigen::Map<const typename Camera::Params> p(params);
  if (!last || last->key != p) {  // NaN never compares equal: never cached as valid
    last.emplace(Entry{p, std::nullopt});
    if (Camera::params_valid(p)) last->camera.emplace(p);
  }
  return last->camera ? &*last->camera : nullptr;
}

}  // namespace conica::calib
