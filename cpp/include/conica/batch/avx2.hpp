// conica/batch/avx2.hpp — four doubles at a time with AVX2 (no FMA, so that
// the kernels round as the scalar models do): the vector type, its
// comparisons and the row-major loads and stores that the model kernels
// (kernels.inc) are written in, compiled for AVX2 by function attributes in any build on x86-64.
#pragma once

#include "conica/batch/isa.hpp"

#if defined(CONICA_BATCH_X86)
#include <immintrin.h>

#include <cmath>
#include <cstddef>
#include <limits>

#include "conica/models/double_sphere.hpp"
#include "conica/models/eucm.hpp"
#include "conica/models/eucmt.hpp"
#include "conica/models/fov.hpp"
#include "conica/models/kannala_brandt.hpp"
#include "conica/models/pinhole.hpp"
#include "conica/models/ucm.hpp"
#include "conica/models/ucmd.hpp"

// Compiled for avx2 by function attributes, without fused multiply-adds
// (the scalar models are compiled without FMA, so that the two round alike).
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#pragma clang fp contract(off)
#else
#pragma GCC push_options
#pragma GCC target("avx2")
#pragma GCC optimize("fp-contract=off")
#endif

namespace conica::batch_detail::avx2 {

inline constexpr std::size_t kLanes = 4;

/// Four doubles, and four lanes' truth values (all bits set or clear).
struct V {
  __m256d v;
};
struct M {
  __m256d m;
};

inline V splat(double x) { return {_mm256_set1_pd(x)}; }
inline V operator+(V a, V b) { return {_mm256_add_pd(a.v, b.v)}; }
inline V operator-(V a, V b) { return {_mm256_sub_pd(a.v, b.v)}; }
inline V operator*(V a, V b) { return {_mm256_mul_pd(a.v, b.v)}; }
inline V operator/(V a, V b) { return {_mm256_div_pd(a.v, b.v)}; }
inline V sqrt(V a) { return {_mm256_sqrt_pd(a.v)}; }
/// Ordered comparisons: false where either side is NaN, as C++'s.
inline M operator<(V a, V b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_LT_OQ)}; }
inline M operator>(V a, V b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_GT_OQ)}; }
inline M operator>=(V a, V b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_GE_OQ)}; }
inline M operator&(M a, M b) { return {_mm256_and_pd(a.m, b.m)}; }
inline M operator|(M a, M b) { return {_mm256_or_pd(a.m, b.m)}; }
inline M operator!(M a) { return {_mm256_xor_pd(a.m, _mm256_castsi256_pd(_mm256_set1_epi64x(-1)))}; }
inline bool any(M a) { return _mm256_movemask_pd(a.m) != 0; }
/// m ? a : b, lane by lane.
inline V select(M m, V a, V b) { return {_mm256_blendv_pd(b.v, a.v, m.m)}; }

/// The lanes of p[0..kLanes), and written back (for the lanes a kernel hands to scalar code).
inline V load(const double* p) { return {_mm256_loadu_pd(p)}; }
inline void store(double* p, V a) { _mm256_storeu_pd(p, a.v); }

/// x, y, z of the four rows p[0..12) (rows of three): pairs of rows loaded
/// as 128-bit halves, then one shuffle per coordinate.
inline void load_rows(const double* p, V& x, V& y, V& z) {
  const __m256d xy02 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(p)), _mm_loadu_pd(p + 6), 1);
  const __m256d zx13 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(p + 2)), _mm_loadu_pd(p + 8), 1);
  const __m256d yz13 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(p + 4)), _mm_loadu_pd(p + 10), 1);
  x.v = _mm256_shuffle_pd(xy02, zx13, 0xA);
  y.v = _mm256_shuffle_pd(xy02, yz13, 0x5);
  z.v = _mm256_shuffle_pd(zx13, yz13, 0xA);
}

/// u, v of the four rows p[0..8) (rows of two).
inline void load_rows(const double* p, V& u, V& v) {
  const __m256d a = _mm256_loadu_pd(p), b = _mm256_loadu_pd(p + 4);
  const __m256d rows02 = _mm256_permute2f128_pd(a, b, 0x20), rows13 = _mm256_permute2f128_pd(a, b, 0x31);
  u.v = _mm256_unpacklo_pd(rows02, rows13);
  v.v = _mm256_unpackhi_pd(rows02, rows13);
}

/// Writes four rows (u, v) to p[0..8).
inline void store_rows(double* p, V u, V v) {
  const __m256d rows02 = _mm256_unpacklo_pd(u.v, v.v), rows13 = _mm256_unpackhi_pd(u.v, v.v);
  _mm256_storeu_pd(p, _mm256_permute2f128_pd(rows02, rows13, 0x20));
  _mm256_storeu_pd(p + 4, _mm256_permute2f128_pd(rows02, rows13, 0x31));
}

/// Writes four rows (x, y, z) to p[0..12): the inverse of load_rows.
inline void store_rows(double* p, V x, V y, V z) {
  const __m256d xy02 = _mm256_shuffle_pd(x.v, y.v, 0x0), zx13 = _mm256_shuffle_pd(z.v, x.v, 0xA),
                yz13 = _mm256_shuffle_pd(y.v, z.v, 0xF);
  _mm_storeu_pd(p, _mm256_castpd256_pd128(xy02));
  _mm_storeu_pd(p + 2, _mm256_castpd256_pd128(zx13));
  _mm_storeu_pd(p + 4, _mm256_castpd256_pd128(yz13));
  _mm_storeu_pd(p + 6, _mm256_extractf128_pd(xy02, 1));
  _mm_storeu_pd(p + 8, _mm256_extractf128_pd(zx13, 1));
  _mm_storeu_pd(p + 10, _mm256_extractf128_pd(yz13, 1));
}

/// Writes the four lanes of m as four bools.
inline void store_flags(bool* out, M m) {
  const int bits = _mm256_movemask_pd(m.m);
  for (int k = 0; k < 4; ++k) out[k] = (bits >> k) & 1;
}

#include "conica/batch/kernels.inc"

}  // namespace conica::batch_detail::avx2

#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

#endif  // CONICA_BATCH_X86
