// conica/batch/parallel.hpp — a batch split across the machine's cores.
#pragma once

#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

namespace conica {

/// Rows per thread below which a batch runs on the calling thread alone
/// (starting a thread costs about as much as this many projections).
inline constexpr std::size_t kRowsPerThreadMin = std::size_t(1) << 15;

/// Runs body(begin, end) over [0, n), split across at most max_threads
/// threads (0: one per core) when the batch is large enough to pay for
/// starting them; the calling thread takes the first part. body must be safe
/// to run concurrently on disjoint ranges (the models' const methods are).
template <typename Body>
void parallel_rows(std::size_t n, Body&& body, unsigned max_threads = 0) {
  const std::size_t cores = max_threads > 0 ? max_threads : std::max(1u, std::thread::hardware_concurrency());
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

}  // namespace conica
