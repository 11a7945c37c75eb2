// cpp/python/eucm_avx512.cpp — see eucm_avx512.hpp. Built with AVX-512
// flags where the compiler takes them (CMakeLists.txt), and chosen at run
// time by CPU; elsewhere the kernels do no rows. Every operation
// is the scalar model's, in its order (IEEE division and square root, no
// fused multiply-add: compiled with -ffp-contract=off), so that the results
// are the scalar model's bit for bit.
#include "eucm_avx512.hpp"

#if defined(__AVX512F__) && defined(__BMI2__)
#include <immintrin.h>

#include <cstdint>
#include <cstring>
#include <limits>
#endif

namespace conica_python {

#if defined(__AVX512F__) && defined(__BMI2__)

namespace {

constexpr std::size_t kLanes = 8;

__m512d splat(double v) { return _mm512_set1_pd(v); }

/// The eight valid flags of `mask` as eight bools.
void store_flags(__mmask8 mask, bool* out) {
  const std::uint64_t bytes = _pdep_u64(mask, 0x0101010101010101ULL);
  std::memcpy(out, &bytes, sizeof(bytes));
}

bool cpu_has_avx512() {
  static const bool available = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("bmi2");
  return available;
}

}  // namespace

std::size_t eucm_project_avx512(const conica::EUCM<double>& camera, const double* X, std::size_t n, double* uv,
                                bool* valid) {
  if (!cpu_has_avx512()) return 0;
  const auto& p = camera.params();
  const double alpha = p[4], beta = p[5];
  // EUCM::valid_given_eta: z (2 alpha - 1) >= (alpha - 1) eta where alpha > 0.5;
  // 0 >= -eta, true for every eta > 0, where alpha <= 0.5.
  const bool fold = alpha > 0.5;
  const __m512d a = splat(alpha), b = splat(beta), g = splat(1 - alpha), fu = splat(p[0]), fv = splat(p[1]),
                u0 = splat(p[2]), v0 = splat(p[3]), zero = _mm512_setzero_pd(),
                inf = splat(std::numeric_limits<double>::infinity()),
                nan = splat(std::numeric_limits<double>::quiet_NaN()), c_z = splat(fold ? 2 * alpha - 1 : 0.0),
                c_eta = splat(fold ? alpha - 1 : -1.0);
  // Eight rows of X are 24 doubles in three registers; x, y, z gathered by two permutes each.
  const __m512i x01 = _mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0), x2 = _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 10, 13);
  const __m512i y01 = _mm512_setr_epi64(1, 4, 7, 10, 13, 0, 0, 0), y2 = _mm512_setr_epi64(0, 1, 2, 3, 4, 8, 11, 14);
  const __m512i z01 = _mm512_setr_epi64(2, 5, 8, 11, 14, 0, 0, 0), z2 = _mm512_setr_epi64(0, 1, 2, 3, 4, 9, 12, 15);
  const __m512i uv_lo = _mm512_setr_epi64(0, 8, 1, 9, 2, 10, 3, 11),
                uv_hi = _mm512_setr_epi64(4, 12, 5, 13, 6, 14, 7, 15);
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    const double* row = X + 3 * i;
    const __m512d r0 = _mm512_loadu_pd(row), r1 = _mm512_loadu_pd(row + 8), r2 = _mm512_loadu_pd(row + 16);
    const __m512d x = _mm512_permutex2var_pd(_mm512_permutex2var_pd(r0, x01, r1), x2, r2);
    const __m512d y = _mm512_permutex2var_pd(_mm512_permutex2var_pd(r0, y01, r1), y2, r2);
    const __m512d z = _mm512_permutex2var_pd(_mm512_permutex2var_pd(r0, z01, r1), z2, r2);
    const __m512d rho = _mm512_sqrt_pd(_mm512_add_pd(
        _mm512_mul_pd(b, _mm512_add_pd(_mm512_mul_pd(x, x), _mm512_mul_pd(y, y))), _mm512_mul_pd(z, z)));  // eq. 11
    const __m512d eta = _mm512_add_pd(_mm512_mul_pd(a, rho), _mm512_mul_pd(g, z));                         // eq. 20
    const __mmask8 ok = _mm512_cmp_pd_mask(eta, zero, _CMP_GT_OQ) & _mm512_cmp_pd_mask(eta, inf, _CMP_LT_OQ) &
                        _mm512_cmp_pd_mask(_mm512_mul_pd(z, c_z), _mm512_mul_pd(c_eta, eta), _CMP_GE_OQ);
    const __m512d u = _mm512_mask_blend_pd(ok, nan, _mm512_add_pd(_mm512_mul_pd(fu, _mm512_div_pd(x, eta)), u0));
    const __m512d v = _mm512_mask_blend_pd(ok, nan, _mm512_add_pd(_mm512_mul_pd(fv, _mm512_div_pd(y, eta)), v0));
    _mm512_storeu_pd(uv + 2 * i, _mm512_permutex2var_pd(u, uv_lo, v));
    _mm512_storeu_pd(uv + 2 * i + 8, _mm512_permutex2var_pd(u, uv_hi, v));
    store_flags(ok, valid + i);
  }
  return i;
}

std::size_t eucm_unproject_avx512(const conica::EUCM<double>& camera, const double* uv, std::size_t n, double* rays,
                                  bool* valid) {
  if (!cpu_has_avx512()) return 0;
  const auto& p = camera.params();
  const double alpha = p[4], beta = p[5];
  // The constants of eucm_surface (detail/eucm_lift.hpp) in its order of operations.
  const __m512d a = splat(alpha), one = splat(1.0), zero = _mm512_setzero_pd(),
                inf = splat(std::numeric_limits<double>::infinity()),
                nan = splat(std::numeric_limits<double>::quiet_NaN()), disc_k = splat((2 * alpha - 1) * beta),
                num_k = splat(alpha * alpha * beta), u0 = splat(p[2]), v0 = splat(p[3]), inv_fu = splat(1 / p[0]),
                inv_fv = splat(1 / p[1]);
  const __m512i even = _mm512_setr_epi64(0, 2, 4, 6, 8, 10, 12, 14), odd = _mm512_setr_epi64(1, 3, 5, 7, 9, 11, 13, 15);
  // (x, y, z) of eight rays into 24 consecutive doubles: x and y paired first, then z put between.
  const __m512i xy_lo = _mm512_setr_epi64(0, 8, 1, 9, 2, 10, 3, 11),
                xy_hi = _mm512_setr_epi64(4, 12, 5, 13, 6, 14, 7, 15);
  const __m512i out0 = _mm512_setr_epi64(0, 1, 8, 2, 3, 9, 4, 5);
  const __m512i mid = _mm512_setr_epi64(0, 6, 7, 0, 8, 9, 0, 10), out1 = _mm512_setr_epi64(10, 1, 2, 11, 4, 5, 12, 7);
  const __m512i out2 = _mm512_setr_epi64(3, 13, 4, 5, 14, 6, 7, 15);
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    const __m512d p0 = _mm512_loadu_pd(uv + 2 * i), p1 = _mm512_loadu_pd(uv + 2 * i + 8);
    const __m512d mx = _mm512_mul_pd(_mm512_sub_pd(_mm512_permutex2var_pd(p0, even, p1), u0), inv_fu);
    const __m512d my = _mm512_mul_pd(_mm512_sub_pd(_mm512_permutex2var_pd(p0, odd, p1), v0), inv_fv);
    const __m512d r2 = _mm512_add_pd(_mm512_mul_pd(mx, mx), _mm512_mul_pd(my, my));
    const __m512d disc = _mm512_sub_pd(one, _mm512_mul_pd(disc_k, r2));  // eq. 38
    const __mmask8 ok = _mm512_cmp_pd_mask(disc, zero, _CMP_GE_OQ) & _mm512_cmp_pd_mask(r2, inf, _CMP_LT_OQ);
    const __m512d root = _mm512_sqrt_pd(_mm512_max_pd(disc, zero));
    const __m512d num = _mm512_sub_pd(one, _mm512_mul_pd(num_k, r2));  // eq. 37
    const __m512d den = _mm512_sub_pd(_mm512_add_pd(_mm512_mul_pd(a, root), one), a);
    // The ray through (den mx, den my, num), or (mx, my, 0) where den = 0 (alpha = 1 on the eq. 39 boundary).
    const __mmask8 lifted = _mm512_cmp_pd_mask(den, zero, _CMP_GT_OQ);
    const __m512d qx = _mm512_mask_mul_pd(mx, lifted, den, mx), qy = _mm512_mask_mul_pd(my, lifted, den, my);
    const __m512d qz = _mm512_maskz_mov_pd(lifted, num);
    const __m512d norm2 =
        _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(qx, qx), _mm512_mul_pd(qy, qy)), _mm512_mul_pd(qz, qz));
    const __m512d scale = _mm512_mask_blend_pd(ok, nan, _mm512_div_pd(one, _mm512_sqrt_pd(norm2)));
    __m512d rx = _mm512_mul_pd(qx, scale), ry = _mm512_mul_pd(qy, scale), rz = _mm512_mul_pd(qz, scale);
    const __mmask8 flat = ok & ~lifted;  // rare: divided by |m| as EUCM::unproject does
    if (flat) {
      const __m512d norm_m = _mm512_sqrt_pd(r2);
      rx = _mm512_mask_div_pd(rx, flat, mx, norm_m);
      ry = _mm512_mask_div_pd(ry, flat, my, norm_m);
    }
    const __m512d xy0 = _mm512_permutex2var_pd(rx, xy_lo, ry), xy1 = _mm512_permutex2var_pd(rx, xy_hi, ry);
    double* out = rays + 3 * i;
    _mm512_storeu_pd(out, _mm512_permutex2var_pd(xy0, out0, rz));
    _mm512_storeu_pd(out + 8, _mm512_permutex2var_pd(_mm512_permutex2var_pd(xy0, mid, xy1), out1, rz));
    _mm512_storeu_pd(out + 16, _mm512_permutex2var_pd(xy1, out2, rz));
    store_flags(ok, valid + i);
  }
  return i;
}

#else  // this build has no AVX-512 kernels

std::size_t eucm_project_avx512(const conica::EUCM<double>&, const double*, std::size_t, double*, bool*) { return 0; }
std::size_t eucm_unproject_avx512(const conica::EUCM<double>&, const double*, std::size_t, double*, bool*) { return 0; }

#endif

}  // namespace conica_python
