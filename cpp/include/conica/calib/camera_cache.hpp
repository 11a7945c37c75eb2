// conica/calib/camera_cache.hpp — the camera of a parameter vector, built
// once per thread and parameter values rather than once per corner.
//
// Ceres evaluates every corner's residual block at the same intrinsics, and
// building a camera is not free for every model: the distortion models find
// the fold of their radial mapping in the constructor (kb4 ~5 us, pinhole and
// ucmd ~40 us, against ~3 ns for eucm, measured on the development machine). A camera
// depends only on its parameter values, so a cache keyed by the values is
// exact; it is thread-local because Ceres evaluates blocks on several threads.
// It holds several cameras because a rig's corners interleave its cameras
// (camera 0, camera 1, ... for each frame): with one slot, a rig of two UCM-D
// cameras rebuilt a camera at every corner and its joint solve on the 34 jy
// pairs took 79 s against 0.7 s for KB4 (tests/calib/camera_cache_test.cpp).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <optional>

namespace conica::calib {

/// Cameras of one model kept per thread: enough for the cameras of a rig
/// that share a model; beyond it the oldest is rebuilt when next asked for.
inline constexpr std::size_t kCachedCameras = 8;

/// The camera of params[0 .. kNumParams), or nullptr where they are outside
/// the model's domain (Camera::params_valid). Valid until the next call on
/// the same thread.
template <typename Camera>
const Camera* cached_camera(const double* params) {
  struct Entry {
    typename Camera::Params key;
    std::optional<Camera> camera;  // empty: key is outside the domain
  };
  thread_local std::array<std::optional<Entry>, kCachedCameras> entries;
  thread_local std::size_t oldest = 0;
  const Eigen::Map<const typename Camera::Params> p(params);
  for (const auto& entry : entries) {
    if (entry && entry->key == p) return entry->camera ? &*entry->camera : nullptr;  // NaN never equals: not cached
  }
  auto& entry = entries[oldest];
  oldest = (oldest + 1) % kCachedCameras;
  entry.emplace(Entry{p, std::nullopt});
  if (Camera::params_valid(p)) entry->camera.emplace(p);
  return entry->camera ? &*entry->camera : nullptr;
}

}  // namespace conica::calib
