// conica/batch/isa.hpp — which instruction set the batch calls
// (conica/batch.hpp) run their kernels with: the widest this CPU and this
// compiler have, chosen once at run time on x86 (__builtin_cpu_supports),
// capped by the environment variable CONICA_SIMD=scalar|avx2|avx512|neon
// (read once) and settable by set_batch_isa, to measure or test a narrower one.
#pragma once

#include <atomic>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

// The kernels this compiler can build: x86-64 GCC/Clang compile AVX2 and
// AVX-512 in any build (function target attributes, no global -m flags);
// AArch64 always has NEON.
#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
#define CONICA_BATCH_X86 1
#endif
#if defined(__aarch64__) && defined(__ARM_NEON)
#define CONICA_BATCH_NEON 1
#endif

namespace conica {

/// An instruction set for the batch kernels, narrowest first.
enum class BatchIsa { scalar = 0, avx2 = 1, avx512 = 2, neon = 3 };

/// "scalar", "avx2", "avx512" or "neon".
inline const char* to_string(BatchIsa isa) {
  switch (isa) {
    case BatchIsa::avx2:
      return "avx2";
    case BatchIsa::avx512:
      return "avx512";
    case BatchIsa::neon:
      return "neon";
    case BatchIsa::scalar:
      break;
  }
  return "scalar";
}

/// The BatchIsa named `name` (as to_string spells it); throws
/// std::invalid_argument for any other name, naming `what` it came from.
inline BatchIsa batch_isa_from_string(std::string_view name, std::string_view what = "batch ISA") {
  for (BatchIsa isa : {BatchIsa::scalar, BatchIsa::avx2, BatchIsa::avx512, BatchIsa::neon}) {
    if (name == to_string(isa)) return isa;
  }
  throw std::invalid_argument(std::string(what) + " '" + std::string(name) +
                              "' is not one of scalar, avx2, avx512, neon");
}

/// Whether this CPU runs, and this build has, the kernels of `isa`.
inline bool batch_isa_available(BatchIsa isa) {
  switch (isa) {
    case BatchIsa::scalar:
      return true;
#if defined(CONICA_BATCH_X86)
    case BatchIsa::avx2:
      return __builtin_cpu_supports("avx2");
    case BatchIsa::avx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("bmi2");
#endif
#if defined(CONICA_BATCH_NEON)
    case BatchIsa::neon:
      return true;
#endif
    default:
      return false;
  }
}

/// Every instruction set batch_isa_available says yes to, narrowest first.
inline std::vector<BatchIsa> available_batch_isas() {
  std::vector<BatchIsa> out;
  for (BatchIsa isa : {BatchIsa::scalar, BatchIsa::avx2, BatchIsa::avx512, BatchIsa::neon}) {
    if (batch_isa_available(isa)) out.push_back(isa);
  }
  return out;
}

namespace batch_detail {

/// The widest available instruction set, or the widest available one no
/// wider than CONICA_SIMD's where that variable is set (scalar caps every
/// CPU; avx2 and avx512 cap x86, neon ARM). Throws std::invalid_argument for
/// an unknown CONICA_SIMD value.
inline BatchIsa default_batch_isa() {
  const std::vector<BatchIsa> available = available_batch_isas();
  const char* env = std::getenv("CONICA_SIMD");
  if (env == nullptr || *env == '\0') return available.back();
  const BatchIsa cap = batch_isa_from_string(env, "CONICA_SIMD");
  BatchIsa chosen = BatchIsa::scalar;
  for (BatchIsa isa : available) {
    const bool same_family = (isa == BatchIsa::neon) == (cap == BatchIsa::neon);
    if (isa != BatchIsa::scalar && same_family && static_cast<int>(isa) <= static_cast<int>(cap)) chosen = isa;
  }
  return chosen;
}

/// The instruction set in use: default_batch_isa() until set_batch_isa.
inline std::atomic<BatchIsa>& batch_isa_state() {
  static std::atomic<BatchIsa> state(default_batch_isa());
  return state;
}

}  // namespace batch_detail

/// The instruction set the batch calls use now.
inline BatchIsa batch_isa() { return batch_detail::batch_isa_state().load(std::memory_order_relaxed); }

/// Makes every later batch call use `isa` (process-wide); throws
/// std::invalid_argument where it is not available here.
inline void set_batch_isa(BatchIsa isa) {
  if (!batch_isa_available(isa)) {
    throw std::invalid_argument(std::string("batch ISA '") + to_string(isa) + "' is not available on this CPU");
  }
  batch_detail::batch_isa_state().store(isa, std::memory_order_relaxed);
}

}  // namespace conica
