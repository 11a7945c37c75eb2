// conica/geometry/rectify.hpp — rectification maps from a camera to a virtual
// view (the undistortion of the paper's Fig. 8 and 9), in the form cv::remap
// takes.
//
// For every output pixel (u, v) of the view:
//   ray_virtual = view.ray(u, v)                      (views.hpp)
//   ray_source  = R_source_from_virtual ray_virtual   (rotation.hpp)
//   (map_x, map_y) = camera.project(ray_source)       (the source model)
// A pixel is masked (map value kMaskedValue = -1 in both maps, mask 0) where
// the view has no ray, the ray does not project validly through the source
// model, or the projection falls outside [0, width - 1] x [0, height - 1], the
// region where bilinear interpolation reads only pixels of the source image.
// With cv::remap and BORDER_CONSTANT masked pixels come out black, never as a
// smeared copy of the image edge.
//
// Layout: map_x, map_y and mask are row-major arrays of view.k.height rows of
// view.k.width values, as cv::remap's CV_32FC1 maps.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <thread>
#include <vector>

#include "conica/geometry/rotation.hpp"
#include "conica/geometry/views.hpp"
#include "conica/types.hpp"

namespace conica::geometry {

/// The map value of a pixel with no valid source.
inline constexpr float kMaskedValue = -1.0f;

/// Size of the source image, in pixels.
struct ImageSize {
  int width, height;
};

/// Fills rows [row_begin, row_end) of the maps (see the header comment).
/// The rotation is applied on plain scalars rather than as an Eigen
/// expression: that keeps the loop fast also in builds optimised for size
/// (nanobind modules default to -Os, which stops Eigen's inlining).
template <typename Camera, typename View>
void rectify_rows(const Camera& camera, ImageSize source, const View& view, const Mat33& R_source_from_virtual,
                  int row_begin, int row_end, float* map_x, float* map_y, std::uint8_t* mask) {
  const double u_max = source.width - 1.0, v_max = source.height - 1.0;
  double R[9];
  for (int i = 0; i < 9; ++i) R[i] = R_source_from_virtual(i / 3, i % 3);
  Vec3<double> ray, ray_source;
  Vec2<double> uv = Vec2<double>::Zero();  // read only where a projection wrote it
  for (int v = row_begin; v < row_end; ++v) {
    for (int u = 0; u < view.k.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * view.k.width + u;
      bool ok = view.ray(u, v, ray);
      if (ok) {
        const double* d = ray.data();
        double* s = ray_source.data();
        for (int j = 0; j < 3; ++j) s[j] = R[3 * j] * d[0] + R[3 * j + 1] * d[1] + R[3 * j + 2] * d[2];
        ok = camera.project(ray_source, uv);
      }
      const double pu = uv.data()[0], pv = uv.data()[1];
      ok = ok && pu >= 0.0 && pu <= u_max && pv >= 0.0 && pv <= v_max;
      map_x[i] = ok ? static_cast<float>(pu) : kMaskedValue;
      map_y[i] = ok ? static_cast<float>(pv) : kMaskedValue;
      if (mask) mask[i] = ok ? 1 : 0;
    }
  }
}

/// The maps over the whole view, split by rows over `num_threads` threads
/// (at least 1). `mask` may be null.
template <typename Camera, typename View>
void rectify_maps(const Camera& camera, ImageSize source, const View& view, const Mat33& R_source_from_virtual,
                  float* map_x, float* map_y, std::uint8_t* mask, int num_threads = 1) {
  if (source.width <= 0 || source.height <= 0 || view.k.width <= 0 || view.k.height <= 0) {
    throw std::invalid_argument("rectify_maps: image sizes must be positive");
  }
  const int threads = std::max(1, std::min(num_threads, view.k.height));
  if (threads == 1) {
    rectify_rows(camera, source, view, R_source_from_virtual, 0, view.k.height, map_x, map_y, mask);
    return;
  }
  std::vector<std::thread> workers;
  workers.reserve(threads);
  for (int t = 0; t < threads; ++t) {
    const int begin = view.k.height * t / threads, end = view.k.height * (t + 1) / threads;
    workers.emplace_back(
        [&, begin, end] { rectify_rows(camera, source, view, R_source_from_virtual, begin, end, map_x, map_y, mask); });
  }
  for (auto& w : workers) w.join();
}

}  // namespace conica::geometry
