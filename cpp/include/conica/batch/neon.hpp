// conica/batch/neon.hpp — two doubles at a time with AArch64 NEON (always
// present there): the vector type, its comparisons and the row-major loads
// and stores that the model kernels (kernels.inc) are written in. Compiled
// without fused multiply-adds (fp-contract off), so that
// the kernels round as the scalar models do where those are compiled so too.
#pragma once

#include "conica/batch/isa.hpp"

#if defined(CONICA_BATCH_NEON)
#include <arm_neon.h>

#include <cstddef>
#include <cstdint>
#include <limits>

#include "conica/models/double_sphere.hpp"
#include "conica/models/eucm.hpp"
#include "conica/models/eucmt.hpp"
#include "conica/models/fov.hpp"
#include "conica/models/kannala_brandt.hpp"
#include "conica/models/pinhole.hpp"
#include "conica/models/ucm.hpp"
#include "conica/models/ucmd.hpp"

#if defined(__clang__)
#pragma clang fp contract(off)
#elif defined(__GNUC__)
#pragma GCC push_options
#pragma GCC optimize("fp-contract=off")
#endif

namespace conica::batch_detail::neon {

inline constexpr std::size_t kLanes = 2;

/// Two doubles, and two lanes' truth values (all bits set or clear).
struct V {
  float64x2_t v;
};
struct M {
  uint64x2_t m;
};

inline V splat(double x) { return {vdupq_n_f64(x)}; }
inline V operator+(V a, V b) { return {vaddq_f64(a.v, b.v)}; }
inline V operator-(V a, V b) { return {vsubq_f64(a.v, b.v)}; }
inline V operator*(V a, V b) { return {vmulq_f64(a.v, b.v)}; }
inline V operator/(V a, V b) { return {vdivq_f64(a.v, b.v)}; }
inline V sqrt(V a) { return {vsqrtq_f64(a.v)}; }
/// Comparisons: false where either side is NaN, as C++'s.
inline M operator<(V a, V b) { return {vcltq_f64(a.v, b.v)}; }
inline M operator>(V a, V b) { return {vcgtq_f64(a.v, b.v)}; }
inline M operator>=(V a, V b) { return {vcgeq_f64(a.v, b.v)}; }
inline M operator&(M a, M b) { return {vandq_u64(a.m, b.m)}; }
inline M operator|(M a, M b) { return {vorrq_u64(a.m, b.m)}; }
inline M operator!(M a) { return {veorq_u64(a.m, vdupq_n_u64(~std::uint64_t(0)))}; }
inline bool any(M a) { return (vgetq_lane_u64(a.m, 0) | vgetq_lane_u64(a.m, 1)) != 0; }
/// m ? a : b, lane by lane.
inline V select(M m, V a, V b) { return {vbslq_f64(m.m, a.v, b.v)}; }

/// The lanes of p[0..kLanes), and written back (for the lanes a kernel hands to scalar code).
inline V load(const double* p) { return {vld1q_f64(p)}; }
inline void store(double* p, V a) { vst1q_f64(p, a.v); }

/// x, y, z of the two rows p[0..6).
inline void load_rows(const double* p, V& x, V& y, V& z) {
  const float64x2x3_t r = vld3q_f64(p);
  x.v = r.val[0];
  y.v = r.val[1];
  z.v = r.val[2];
}

/// u, v of the two rows p[0..4).
inline void load_rows(const double* p, V& u, V& v) {
  const float64x2x2_t r = vld2q_f64(p);
  u.v = r.val[0];
  v.v = r.val[1];
}

/// Writes two rows (u, v) to p[0..4).
inline void store_rows(double* p, V u, V v) { vst2q_f64(p, float64x2x2_t{{u.v, v.v}}); }

/// Writes two rows (x, y, z) to p[0..6).
inline void store_rows(double* p, V x, V y, V z) { vst3q_f64(p, float64x2x3_t{{x.v, y.v, z.v}}); }

/// Writes the two lanes of m as two bools.
inline void store_flags(bool* out, M m) {
  out[0] = vgetq_lane_u64(m.m, 0) != 0;
  out[1] = vgetq_lane_u64(m.m, 1) != 0;
}

#include "conica/batch/kernels.inc"

}  // namespace conica::batch_detail::neon

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC pop_options
#endif

#endif  // CONICA_BATCH_NEON
