// conica/batch/avx512.hpp — eight doubles at a time with AVX-512F: the
// vector type, its comparisons and the row-major loads and stores that the
// model kernels (kernels.inc) are written in, compiled for AVX-512 by
// function attributes in any build on x86-64.
#pragma once

#include "conica/batch/isa.hpp"

#if defined(CONICA_BATCH_X86)
#include <immintrin.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

#include "conica/models/double_sphere.hpp"
#include "conica/models/eucm.hpp"
#include "conica/models/eucmt.hpp"
#include "conica/models/fov.hpp"
#include "conica/models/kannala_brandt.hpp"
#include "conica/models/pinhole.hpp"
#include "conica/models/ucm.hpp"
#include "conica/models/ucmd.hpp"

// Compiled for avx512f,bmi2 by function attributes, without fused multiply-adds
// (the scalar models are compiled without FMA, so that the two round alike).
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx512f,bmi2"))), apply_to = function)
#pragma clang fp contract(off)
#else
#pragma GCC push_options
#pragma GCC target("avx512f,bmi2")
#pragma GCC optimize("fp-contract=off")
#endif

namespace conica::batch_detail::avx512 {

inline constexpr std::size_t kLanes = 8;

/// Eight doubles, and eight lanes' truth values.
struct V {
  __m512d v;
};
struct M {
  __mmask8 m;
};

inline V splat(double x) { return {_mm512_set1_pd(x)}; }
inline V operator+(V a, V b) { return {_mm512_add_pd(a.v, b.v)}; }
inline V operator-(V a, V b) { return {_mm512_sub_pd(a.v, b.v)}; }
inline V operator*(V a, V b) { return {_mm512_mul_pd(a.v, b.v)}; }
inline V operator/(V a, V b) { return {_mm512_div_pd(a.v, b.v)}; }
/// (Zero-masked with every lane set: _mm512_sqrt_pd trips GCC 12's maybe-uninitialized warning.)
inline V sqrt(V a) { return {_mm512_maskz_sqrt_pd(0xFF, a.v)}; }
/// Ordered comparisons: false where either side is NaN, as C++'s.
inline M operator<(V a, V b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_LT_OQ)}; }
inline M operator>(V a, V b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_GT_OQ)}; }
inline M operator>=(V a, V b) { return {_mm512_cmp_pd_mask(a.v, b.v, _CMP_GE_OQ)}; }
inline M operator&(M a, M b) { return {static_cast<__mmask8>(a.m & b.m)}; }
inline M operator|(M a, M b) { return {static_cast<__mmask8>(a.m | b.m)}; }
inline M operator!(M a) { return {static_cast<__mmask8>(~a.m)}; }
inline bool any(M a) { return a.m != 0; }
/// m ? a : b, lane by lane.
inline V select(M m, V a, V b) { return {_mm512_mask_blend_pd(m.m, b.v, a.v)}; }

/// The lanes of p[0..kLanes), and written back (for the lanes a kernel hands to scalar code).
inline V load(const double* p) { return {_mm512_loadu_pd(p)}; }
inline void store(double* p, V a) { _mm512_storeu_pd(p, a.v); }

/// x, y, z of the eight rows p[0..24) (rows of three).
inline void load_rows(const double* p, V& x, V& y, V& z) {
  const __m512d r0 = _mm512_loadu_pd(p), r1 = _mm512_loadu_pd(p + 8), r2 = _mm512_loadu_pd(p + 16);
  const __m512i x01 = _mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0), x2 = _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 10, 13);
  const __m512i y01 = _mm512_setr_epi64(1, 4, 7, 10, 13, 0, 0, 0), y2 = _mm512_setr_epi64(0, 1, 2, 3, 4, 8, 11, 14);
  const __m512i z01 = _mm512_setr_epi64(2, 5, 8, 11, 14, 0, 0, 0), z2 = _mm512_setr_epi64(0, 1, 2, 3, 4, 9, 12, 15);
  x.v = _mm512_permutex2var_pd(_mm512_permutex2var_pd(r0, x01, r1), x2, r2);
  y.v = _mm512_permutex2var_pd(_mm512_permutex2var_pd(r0, y01, r1), y2, r2);
  z.v = _mm512_permutex2var_pd(_mm512_permutex2var_pd(r0, z01, r1), z2, r2);
}

/// u, v of the eight rows p[0..16) (rows of two).
inline void load_rows(const double* p, V& u, V& v) {
  const __m512d p0 = _mm512_loadu_pd(p), p1 = _mm512_loadu_pd(p + 8);
  u.v = _mm512_permutex2var_pd(p0, _mm512_setr_epi64(0, 2, 4, 6, 8, 10, 12, 14), p1);
  v.v = _mm512_permutex2var_pd(p0, _mm512_setr_epi64(1, 3, 5, 7, 9, 11, 13, 15), p1);
}

/// Writes eight rows (u, v) to p[0..16).
inline void store_rows(double* p, V u, V v) {
  _mm512_storeu_pd(p, _mm512_permutex2var_pd(u.v, _mm512_setr_epi64(0, 8, 1, 9, 2, 10, 3, 11), v.v));
  _mm512_storeu_pd(p + 8, _mm512_permutex2var_pd(u.v, _mm512_setr_epi64(4, 12, 5, 13, 6, 14, 7, 15), v.v));
}

/// Writes eight rows (x, y, z) to p[0..24): x and y paired first, then z put between.
inline void store_rows(double* p, V x, V y, V z) {
  const __m512d xy0 = _mm512_permutex2var_pd(x.v, _mm512_setr_epi64(0, 8, 1, 9, 2, 10, 3, 11), y.v);
  const __m512d xy1 = _mm512_permutex2var_pd(x.v, _mm512_setr_epi64(4, 12, 5, 13, 6, 14, 7, 15), y.v);
  const __m512i out0 = _mm512_setr_epi64(0, 1, 8, 2, 3, 9, 4, 5);
  const __m512i mid = _mm512_setr_epi64(0, 6, 7, 0, 8, 9, 0, 10), out1 = _mm512_setr_epi64(10, 1, 2, 11, 4, 5, 12, 7);
  const __m512i out2 = _mm512_setr_epi64(3, 13, 4, 5, 14, 6, 7, 15);
  _mm512_storeu_pd(p, _mm512_permutex2var_pd(xy0, out0, z.v));
  _mm512_storeu_pd(p + 8, _mm512_permutex2var_pd(_mm512_permutex2var_pd(xy0, mid, xy1), out1, z.v));
  _mm512_storeu_pd(p + 16, _mm512_permutex2var_pd(xy1, out2, z.v));
}

/// Writes the eight lanes of m as eight bools.
inline void store_flags(bool* out, M m) {
  const std::uint64_t bytes = _pdep_u64(m.m, 0x0101010101010101ULL);
  std::memcpy(out, &bytes, sizeof(bytes));
}

#include "conica/batch/kernels.inc"

}  // namespace conica::batch_detail::avx512

#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

#endif  // CONICA_BATCH_X86
