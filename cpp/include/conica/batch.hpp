// conica/batch.hpp — project and unproject whole batches of points and pixels
// for every registered model (and AnyCamera), over contiguous row-major
// double arrays, split across the cores when large, with vector kernels
// (AVX-512, AVX2 or NEON, chosen at run time; conica/batch/isa.hpp) for
// every model both ways (EUCMT's included) but the splined EUCM, which runs
// the scalar model on every row (conica/batch/dispatch.hpp). The results are the scalar model's
// bit for bit: pixels, rays, valid flags and the NaN outputs of invalid rows;
// but KB4's and FOV's pixels and rays, whose atan2, sin and cos are vector
// polynomials, lie within a stated bound of them (kProjectTolerance,
// kUnprojectTolerance), their valid flags still exact.
//
//   conica::EUCM<double> cam(params);
//   conica::project_batch(cam, points.data(), n, pixels.data(), valid.get());
//   conica::set_batch_isa(conica::BatchIsa::avx2);  // or CONICA_SIMD=avx2
#pragma once

#include <cstddef>
#include <variant>

#include "conica/batch/dispatch.hpp"
#include "conica/batch/isa.hpp"
#include "conica/batch/parallel.hpp"
#include "conica/registry.hpp"

namespace conica {

/// pixels (n x 2) and valid (n) of the points (n x 3), as camera.project on
/// each row; max_threads caps the threads (0: one per core, 1: the calling
/// thread alone). The arrays must not overlap.
template <typename Camera>
void project_batch(const Camera& camera, const double* points, std::size_t n, double* pixels, bool* valid,
                   unsigned max_threads = 0) {
  const BatchIsa isa = batch_isa();
  parallel_rows(
      n,
      [&](std::size_t begin, std::size_t end) {
        const std::size_t done = batch_detail::project_vector(isa, camera, points + 3 * begin, end - begin,
                                                              pixels + 2 * begin, valid + begin);
        const std::size_t i = begin + done;
        batch_detail::project_scalar(camera, points + 3 * i, end - i, pixels + 2 * i, valid + i);
      },
      max_threads);
}

/// rays (n x 3, unit or NaN) and valid (n) of the pixels (n x 2), as
/// camera.unproject on each row; max_threads as project_batch's.
template <typename Camera>
void unproject_batch(const Camera& camera, const double* pixels, std::size_t n, double* rays, bool* valid,
                     unsigned max_threads = 0) {
  const BatchIsa isa = batch_isa();
  parallel_rows(
      n,
      [&](std::size_t begin, std::size_t end) {
        const std::size_t done = batch_detail::unproject_vector(isa, camera, pixels + 2 * begin, end - begin,
                                                                rays + 3 * begin, valid + begin);
        const std::size_t i = begin + done;
        batch_detail::unproject_scalar(camera, pixels + 2 * i, end - i, rays + 3 * i, valid + i);
      },
      max_threads);
}

/// project_batch of whichever model `camera` holds.
inline void project_batch(const AnyCamera<double>& camera, const double* points, std::size_t n, double* pixels,
                          bool* valid, unsigned max_threads = 0) {
  std::visit([&](const auto& c) { project_batch(c, points, n, pixels, valid, max_threads); }, camera);
}

/// unproject_batch of whichever model `camera` holds.
inline void unproject_batch(const AnyCamera<double>& camera, const double* pixels, std::size_t n, double* rays,
                            bool* valid, unsigned max_threads = 0) {
  std::visit([&](const auto& c) { unproject_batch(c, pixels, n, rays, valid, max_threads); }, camera);
}

}  // namespace conica
