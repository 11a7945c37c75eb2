// cpp/python/batch_loops.hpp — the loops behind conica._core's batch calls:
// one model over n rows of contiguous float64 arrays, split across the cores
// when the batch is large, with EUCM's AVX-512 kernels where the CPU has them.
// module.cpp binds them; benchmarks/bench_models.cpp times the same
// functions, so the C++ numbers are those of the Python calls.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <thread>
#include <type_traits>
#include <vector>

#include "conica/types.hpp"
#include "eucm_avx512.hpp"

namespace conica_python {

/// Rows per thread below which a batch runs on the calling thread alone
/// (starting a thread costs about as much as this many projections).
inline constexpr std::size_t kRowsPerThreadMin = std::size_t(1) << 15;

/// Runs body(begin, end) over [0, n), split across the machine's cores when
/// the batch is large enough to pay for starting threads (the models are
/// immutable, so their const methods are safe to share).
template <typename Body>
void parallel_rows(std::size_t n, Body&& body) {
  const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t threads = std::min(cores, n / kRowsPerThreadMin);
  if (threads <= 1) {
    body(std::size_t(0), n);
    return;
  }
  std::vector<std::thread> pool;
  const std::size_t chunk = (n + threads - 1) / threads;
  for (std::size_t t = 1; t < threads; ++t) {
    pool.emplace_back([&, t] { body(t * chunk, std::min(n, (t + 1) * chunk)); });
  }
  body(std::size_t(0), chunk);
  for (auto& th : pool) th.join();
}

/// uv (n x 2) and valid (n) of the points X (n x 3).
template <typename Camera>
void project_rows(const Camera& c, const double* X, std::size_t n, double* uv, bool* valid) {
  parallel_rows(n, [&](std::size_t begin, std::size_t end) {
    std::size_t i = begin;
    if constexpr (std::is_same_v<Camera, conica::EUCM<double>>) {
      i += eucm_project_avx512(c, X + 3 * i, end - i, uv + 2 * i, valid + i);
    }
    for (; i < end; ++i) {
      conica::Vec2<double> q;
      valid[i] = c.project(Eigen::Map<const conica::Vec3<double>>(X + 3 * i), q);
      uv[2 * i] = q[0];
      uv[2 * i + 1] = q[1];
    }
  });
}

/// rays (n x 3) and valid (n) of the pixels uv (n x 2).
template <typename Camera>
void unproject_rows(const Camera& c, const double* uv, std::size_t n, double* rays, bool* valid) {
  parallel_rows(n, [&](std::size_t begin, std::size_t end) {
    std::size_t i = begin;
    if constexpr (std::is_same_v<Camera, conica::EUCM<double>>) {
      i += eucm_unproject_avx512(c, uv + 2 * i, end - i, rays + 3 * i, valid + i);
    }
    for (; i < end; ++i) {
      conica::Vec3<double> r;
      valid[i] = c.unproject(Eigen::Map<const conica::Vec2<double>>(uv + 2 * i), r);
      Eigen::Map<conica::Vec3<double>>(rays + 3 * i) = r;
    }
  });
}

}  // namespace conica_python
