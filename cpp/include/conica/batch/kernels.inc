// conica/batch/kernels.inc — the batch kernels of EUCM, EUCMT (EUCM with two
// tangential terms; EUCM's pieces, eucm_normalized and eucm_lift, shared),
// UCM, Double Sphere, FOV, KB4, UCM-D and pinhole both ways (the iterative
// unprojections of KB4, UCM-D and pinhole their Newton solves lane by lane),
// written once over the vector type V (kLanes doubles), its mask M and the
// row loads and stores of the including ISA header (avx512.hpp,
// avx2.hpp, neon.hpp), which includes this file inside its namespace; no
// include guard.
//
// Each kernel does the leading rows of a batch, n rounded down to a multiple
// of kLanes, and returns how many; the caller runs the scalar model on the
// rest. Every operation is the scalar model's (conica/models/*.hpp) in its
// order (IEEE division and square root, no fused multiply-add), so that the
// pixels, rays and valid flags are the scalar model's bit for bit, and every
// output of an invalid row is NaN as the scalar model writes it. The
// exceptions are std::atan2 (KB4 and FOV projection) and std::sin / std::cos
// (KB4 and FOV unprojection), replaced by vector polynomials that are not bit for bit
// (atan2_upper and sin_cos_upper below): there the pixels and rays lie within
// kProjectTolerance and kUnprojectTolerance (dispatch.hpp) of the scalar
// model's, and the valid flags are still the scalar model's.

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// EUCM's shape as the vector constants of eucm_normalized and eucm_lift:
/// the scalar model's expressions of alpha and beta, evaluated once.
struct EucmShape {
  V a, b, g;        // alpha, beta, 1 - alpha
  V c_z, c_eta;     // valid_given_eta's fold test: z (2 alpha - 1) >= (alpha - 1) eta
  V disc_k, num_k;  // eq. 38's (2 alpha - 1) beta and eq. 37's alpha^2 beta
  bool fold;        // alpha > 0.5: the fold test applies
};

/// The EucmShape of EUCM's alpha and beta.
inline EucmShape eucm_shape(double alpha, double beta) {
  return {splat(alpha),
          splat(beta),
          splat(1.0 - alpha),
          splat(2.0 * alpha - 1.0),
          splat(alpha - 1.0),
          splat((2.0 * alpha - 1.0) * beta),
          splat(alpha * alpha * beta),
          alpha > 0.5};
}

/// EUCM::project's m = (x / eta, y / eta) (eq. 11, 20) and its valid flags
/// (valid_given_eta: eta > 0 and finite, and the fold where alpha > 0.5).
inline M eucm_normalized(const EucmShape& s, V x, V y, V z, V& mx, V& my) {
  const V rho = sqrt(s.b * (x * x + y * y) + z * z);  // eq. 11
  const V eta = s.a * rho + s.g * z;                  // eq. 20
  M ok = (eta > splat(0.0)) & (eta < splat(kInfinity));
  if (s.fold) ok = ok & (z * s.c_z >= s.c_eta * eta);
  mx = x / eta;
  my = y / eta;
  return ok;
}

/// EUCM::project (eq. 11, 20 and the fold of valid_given_eta).
inline std::size_t project(const EUCM<double>& camera, const double* X, std::size_t n, double* uv, bool* valid) {
  const auto& p = camera.params();
  const EucmShape shape = eucm_shape(p[4], p[5]);
  const V fu = splat(p[0]), fv = splat(p[1]), u0 = splat(p[2]), v0 = splat(p[3]), nan = splat(kNaN);
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    V x, y, z, mx, my;
    load_rows(X + 3 * i, x, y, z);
    const M ok = eucm_normalized(shape, x, y, z, mx, my);
    store_rows(uv + 2 * i, select(ok, fu * mx + u0, nan), select(ok, fv * my + v0, nan));
    store_flags(valid + i, ok);
  }
  return i;
}

/// EUCM::unproject after its K^-1: m lifted by detail::eucm_surface
/// (eq. 37-39) and normalised; the unit rays r (NaN where invalid) and the
/// valid flags.
inline M eucm_lift(const EucmShape& s, V mx, V my, V& rx, V& ry, V& rz) {
  const V one = splat(1.0), zero = splat(0.0);
  const V r2 = mx * mx + my * my;
  const V disc = one - s.disc_k * r2;  // eq. 38
  const M ok = (disc >= zero) & (r2 < splat(kInfinity));
  const V num = one - s.num_k * r2;  // eq. 37
  const V den = s.a * sqrt(disc) + one - s.a;
  // The ray through (den mx, den my, num), or (mx, my, 0) / |m| where den = 0 (alpha = 1 on the eq. 39 boundary).
  const M lifted = den > zero;
  const V qx = select(lifted, den * mx, mx), qy = select(lifted, den * my, my), qz = select(lifted, num, zero);
  const V scale = select(ok, one / sqrt(qx * qx + qy * qy + qz * qz), splat(kNaN));
  rx = qx * scale;
  ry = qy * scale;
  rz = qz * scale;
  const M flat = ok & !lifted;
  if (any(flat)) {
    const V norm_m = sqrt(r2);
    rx = select(flat, mx / norm_m, rx);
    ry = select(flat, my / norm_m, ry);
  }
  return ok;
}

/// EUCM::unproject (its K^-1 by 1 / fu, 1 / fv, then eucm_lift).
inline std::size_t unproject(const EUCM<double>& camera, const double* uv, std::size_t n, double* rays, bool* valid) {
  const auto& p = camera.params();
  const EucmShape shape = eucm_shape(p[4], p[5]);
  const V u0 = splat(p[2]), v0 = splat(p[3]), inv_fu = splat(1.0 / p[0]), inv_fv = splat(1.0 / p[1]);
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    V u, v, rx, ry, rz;
    load_rows(uv + 2 * i, u, v);
    const M ok = eucm_lift(shape, (u - u0) * inv_fu, (v - v0) * inv_fv, rx, ry, rz);
    store_rows(rays + 3 * i, rx, ry, rz);
    store_flags(valid + i, ok);
  }
  return i;
}

/// EUCMT::project: the unit EUCM's m (eucm_normalized, then its K, 1 m + 0,
/// as the model's surface_ computes it), then the tilt map n = (mx - t1 t2
/// my, my) / D with D = 1 + t2 mx - t1 my, valid where EUCM's m is and D > 0.
inline std::size_t project(const EUCMT<double>& camera, const double* X, std::size_t n, double* uv, bool* valid) {
  const auto& p = camera.params();
  const EucmShape shape = eucm_shape(p[4], p[5]);
  const V fu = splat(p[0]), fv = splat(p[1]), u0 = splat(p[2]), v0 = splat(p[3]), t1 = splat(p[6]), t2 = splat(p[7]),
          t1t2 = splat(p[6] * p[7]), zero = splat(0.0), one = splat(1.0), nan = splat(kNaN);
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    V x, y, z, ex, ey;
    load_rows(X + 3 * i, x, y, z);
    M ok = eucm_normalized(shape, x, y, z, ex, ey);
    const V mx = one * ex + zero, my = one * ey + zero;
    const V D = one + t2 * mx - t1 * my;  // tilt_denominator
    ok = ok & (D > zero);
    store_rows(uv + 2 * i, select(ok, fu * ((mx - t1t2 * my) / D) + u0, nan), select(ok, fv * (my / D) + v0, nan));
    store_flags(valid + i, ok);
  }
  return i;
}

/// EUCMT::unproject: n = K^-1 p, the tilt map inverted in closed form, m =
/// (a + t1 t2 b, b) / det with det = 1 - t2 a + t1 (1 - t2^2) b, valid where
/// det > 0 and finite (m NaN elsewhere, so that the lift fails there too),
/// then the unit EUCM's K^-1, (m - 0) * 1, and eucm_lift.
inline std::size_t unproject(const EUCMT<double>& camera, const double* uv, std::size_t n, double* rays, bool* valid) {
  const auto& p = camera.params();
  const EucmShape shape = eucm_shape(p[4], p[5]);
  const double t1 = p[6], t2 = p[7];
  const V fu = splat(p[0]), fv = splat(p[1]), u0 = splat(p[2]), v0 = splat(p[3]), vt2 = splat(t2),
          det_k = splat(t1 * (1.0 - t2 * t2)), t1t2 = splat(t1 * t2), zero = splat(0.0), one = splat(1.0),
          inf = splat(kInfinity), nan = splat(kNaN);
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    V u, v, rx, ry, rz;
    load_rows(uv + 2 * i, u, v);
    const V a = (u - u0) / fu, b = (v - v0) / fv;
    const V det = one - vt2 * a + det_k * b;
    const M inverted = (det > zero) & (det < inf);
    const V mx = select(inverted, (a + t1t2 * b) / det, nan), my = select(inverted, b / det, nan);
    const M ok = eucm_lift(shape, (mx - zero) * one, (my - zero) * one, rx, ry, rz);
    store_rows(rays + 3 * i, rx, ry, rz);
    store_flags(valid + i, ok);
  }
  return i;
}

/// UCM::project (eq. 6 and the fold of valid_given_rho).
inline std::size_t project(const UCM<double>& camera, const double* X, std::size_t n, double* uv, bool* valid) {
  const auto& p = camera.params();
  const double xi_value = p[4];
  const bool fold = !(xi_value <= 1.0);  // valid_given_rho's second test
  const V xi = splat(xi_value), fu = splat(p[0]), fv = splat(p[1]), u0 = splat(p[2]), v0 = splat(p[3]),
          zero = splat(0.0), inf = splat(kInfinity), nan = splat(kNaN);
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    V x, y, z;
    load_rows(X + 3 * i, x, y, z);
    const V rho = sqrt(x * x + y * y + z * z);
    const V den = z + xi * rho;  // eq. 6
    M ok = (den > zero) & (rho < inf);
    if (fold) ok = ok & (xi * z + rho >= zero);
    store_rows(uv + 2 * i, select(ok, fu * (x / den) + u0, nan), select(ok, fv * (y / den) + v0, nan));
    store_flags(valid + i, ok);
  }
  return i;
}

/// UCM::unproject's lift of m (on its normalised plane) onto the unit sphere,
/// disc_k = 1 - xi^2: the ray r (NaN where it fails) and its valid flag.
inline M ucm_lift(V xi, V disc_k, V mx, V my, V& rx, V& ry, V& rz) {
  const V one = splat(1.0);
  const V r2 = mx * mx + my * my;
  const V disc = one + disc_k * r2;
  const M ok = (disc >= splat(0.0)) & (r2 < splat(kInfinity));
  const V k = select(ok, (xi + sqrt(disc)) / (one + r2), splat(kNaN));
  rx = k * mx;
  ry = k * my;
  rz = k - xi;
  return ok;
}

/// UCM::unproject (the lift onto the unit sphere).
inline std::size_t unproject(const UCM<double>& camera, const double* uv, std::size_t n, double* rays, bool* valid) {
  const auto& p = camera.params();
  const double xi_value = p[4];
  const V xi = splat(xi_value), disc_k = splat(1.0 - xi_value * xi_value), fu = splat(p[0]), fv = splat(p[1]),
          u0 = splat(p[2]), v0 = splat(p[3]);
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    V u, v;
    load_rows(uv + 2 * i, u, v);
    V rx, ry, rz;
    const M ok = ucm_lift(xi, disc_k, (u - u0) / fu, (v - v0) / fv, rx, ry, rz);
    store_rows(rays + 3 * i, rx, ry, rz);
    store_flags(valid + i, ok);
  }
  return i;
}

/// DoubleSphere::project (and its valid_given).
inline std::size_t project(const DoubleSphere<double>& camera, const double* X, std::size_t n, double* uv,
                           bool* valid) {
  const auto& p = camera.params();
  const double alpha = p[5];
  const bool fold = !(alpha <= 0.5);  // valid_given's two cases
  const V xi = splat(p[4]), a = splat(alpha), g = splat(1.0 - alpha), fu = splat(p[0]), fv = splat(p[1]),
          u0 = splat(p[2]), v0 = splat(p[3]), zero = splat(0.0), inf = splat(kInfinity), nan = splat(kNaN),
          c_zeta = splat(fold ? alpha : 1.0 - alpha), c_d2 = splat(fold ? -(1.0 - alpha) : -alpha);
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    V x, y, z;
    load_rows(X + 3 * i, x, y, z);
    const V d1 = sqrt(x * x + y * y + z * z);
    const V zeta = xi * d1 + z;
    const V d2 = sqrt(x * x + y * y + zeta * zeta);
    const M finite = (d1 > zero) & (d1 < inf) & (d2 > zero);
    const M ok = finite & (fold ? zeta * c_zeta >= c_d2 * d2 : zeta * c_zeta > c_d2 * d2);
    const V den = a * d2 + g * zeta;
    store_rows(uv + 2 * i, select(ok, fu * (x / den) + u0, nan), select(ok, fv * (y / den) + v0, nan));
    store_flags(valid + i, ok);
  }
  return i;
}

/// DoubleSphere::unproject (DS paper eq. 47-50; EUCM's surface with beta = 1).
inline std::size_t unproject(const DoubleSphere<double>& camera, const double* uv, std::size_t n, double* rays,
                             bool* valid) {
  const auto& p = camera.params();
  const double xi_value = p[4], alpha = p[5];
  // detail::eucm_surface(alpha, 1, r2): (2 alpha - 1) * 1 and alpha * alpha * 1 are exact.
  const V xi = splat(xi_value), a = splat(alpha), one = splat(1.0), zero = splat(0.0), inf = splat(kInfinity),
          nan = splat(kNaN), disc_k = splat(2.0 * alpha - 1.0), num_k = splat(alpha * alpha),
          q_k = splat(1.0 - xi_value * xi_value), fu = splat(p[0]), fv = splat(p[1]), u0 = splat(p[2]),
          v0 = splat(p[3]);
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    V u, v;
    load_rows(uv + 2 * i, u, v);
    const V mx = (u - u0) / fu, my = (v - v0) / fv;
    const V r2 = mx * mx + my * my;
    const V disc = one - disc_k * r2;
    const M lifted = (disc >= zero) & (r2 < inf);
    const V den1 = a * sqrt(disc) + one - a;
    const V mz = select(den1 > zero, (one - num_k * r2) / den1, zero);  // detail::eucm_z
    const V q = mz * mz + q_k * r2;
    const M ok = lifted & !(q < zero);
    const V k = select(ok, (mz * xi + sqrt(q)) / (mz * mz + r2), nan);
    store_rows(rays + 3 * i, k * mx, k * my, k * mz - xi);
    store_flags(valid + i, ok);
  }
  return i;
}

/// d md / d m of the distortion: [[j00, j01], [j01, j11]] (symmetric).
struct DistortionJacobian {
  V j00, j01, j11;
};

/// detail::RadialTangential::distort_with (eq. 5, 7) of the points (x, y) on
/// the normalised plane, coefficients c in its order k1..k6, p1, p2, and
/// where J is given its d_md_d_m, in its order.
inline void distort(const V (&c)[8], V x, V y, V& mdx, V& mdy, DistortionJacobian* J = nullptr) {
  const V one = splat(1.0), two = splat(2.0), &p1 = c[6], &p2 = c[7];
  const V r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const V num = one + c[0] * r2 + c[1] * r4 + c[2] * r6;
  const V den = one + c[3] * r2 + c[4] * r4 + c[5] * r6;
  const V inv_den = one / den;
  const V D = num * inv_den;
  mdx = x * D + two * p1 * x * y + p2 * (r2 + two * x * x);
  mdy = y * D + p1 * (r2 + two * y * y) + two * p2 * x * y;
  if (J) {
    const V three = splat(3.0), six = splat(6.0);
    const V d_num = c[0] + two * c[1] * r2 + three * c[2] * r4;
    const V d_den = c[3] + two * c[4] * r2 + three * c[5] * r4;
    const V dD_dr2 = (d_num - D * d_den) * inv_den;
    J->j01 = two * x * y * dD_dr2 + two * p1 * x + two * p2 * y;
    J->j00 = D + two * x * x * dD_dr2 + two * p1 * y + six * p2 * x;
    J->j11 = D + two * y * y * dD_dr2 + six * p1 * y + two * p2 * x;
  }
}

/// Pinhole's coefficients in RadialTangential's order (its kCoeffOfParam:
/// params k1 k2 p1 p2 k3 k4 k5 k6 into k1..k6, p1, p2).
inline void distortion_coeffs(const Pinhole<double>& camera, V (&c)[8]) {
  const auto& p = camera.params();
  const V coeffs[8] = {splat(p[4]),  splat(p[5]),  splat(p[8]), splat(p[9]),
                       splat(p[10]), splat(p[11]), splat(p[6]), splat(p[7])};
  for (int j = 0; j < 8; ++j) c[j] = coeffs[j];
}

/// UCMD's coefficients in RadialTangential's order (its kCoeffOfParam: params
/// k1 k2 k3 k4 k5 into k1, k2, k3 and the tangential p1, p2; k4..k6 of eq. 5 are 0).
inline void distortion_coeffs(const UCMD<double>& camera, V (&c)[8]) {
  const auto& p = camera.params();
  const V zero = splat(0.0);
  const V coeffs[8] = {splat(p[5]), splat(p[6]), splat(p[7]), zero, zero, zero, splat(p[8]), splat(p[9])};
  for (int j = 0; j < 8; ++j) c[j] = coeffs[j];
}

/// Pinhole::project (eq. 3-5 and its valid).
inline std::size_t project(const Pinhole<double>& camera, const double* X, std::size_t n, double* uv, bool* valid) {
  const auto& p = camera.params();
  V c[8];
  distortion_coeffs(camera, c);
  const V fu = splat(p[0]), fv = splat(p[1]), u0 = splat(p[2]), v0 = splat(p[3]), one = splat(1.0), zero = splat(0.0),
          fold_r2 = splat(camera.fold_r2()), nan = splat(kNaN);
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    V x, y, z;
    load_rows(X + 3 * i, x, y, z);
    const M ok = (z > zero) & ((x * x + y * y) / (z * z) < fold_r2);
    const V iz = one / z;
    V mdx, mdy;
    distort(c, x * iz, y * iz, mdx, mdy);
    store_rows(uv + 2 * i, select(ok, fu * mdx + u0, nan), select(ok, fv * mdy + v0, nan));
    store_flags(valid + i, ok);
  }
  return i;
}

/// UCMD::project (eq. 6 on the unit UCM, then eq. 7-8).
inline std::size_t project(const UCMD<double>& camera, const double* X, std::size_t n, double* uv, bool* valid) {
  const auto& p = camera.params();
  const double xi_value = p[4];
  const bool fold = !(xi_value <= 1.0);  // UCM::valid_given_rho's second test
  const V zero = splat(0.0), one = splat(1.0);
  V c[8];
  distortion_coeffs(camera, c);
  const V xi = splat(xi_value), fu = splat(p[0]), fv = splat(p[1]), u0 = splat(p[2]), v0 = splat(p[3]),
          inf = splat(kInfinity), nan = splat(kNaN), fold_r2 = splat(camera.fold_r2());
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    V x, y, z;
    load_rows(X + 3 * i, x, y, z);
    const V rho = sqrt(x * x + y * y + z * z);
    const V den = z + xi * rho;
    M ok = (den > zero) & (rho < inf);
    if (fold) ok = ok & (xi * z + rho >= zero);
    // The unit UCM's pixel_from_normalized, 1 m + 0, as UCMD's sphere_ computes it.
    const V mx = one * (x / den) + zero, my = one * (y / den) + zero;
    ok = ok & (mx * mx + my * my < fold_r2);
    V mdx, mdy;
    distort(c, mx, my, mdx, mdy);
    store_rows(uv + 2 * i, select(ok, fu * mdx + u0, nan), select(ok, fv * mdy + v0, nan));
    store_flags(valid + i, ok);
  }
  return i;
}

// atan2 in vector form, for KB4's and FOV's projections: not bit for bit the
// scalar model's std::atan2 (glibc's is correctly rounded but scalar), but
// within kAtan2Band of it (the measurement in docs/benchmarks.md); lanes whose
// vector angle lies within that band of a validity limit are projected again
// by the scalar model, so that the valid flags are always the scalar model's.

/// pi / 4 as a double (its three low bits are zero, so K pi / 4 for K = 0..4
/// is exact) and pi / 4 minus it (Cody and Waite's split).
inline constexpr double kPiOver4Hi = 0x1.921fb54442d18p-1;
inline constexpr double kPiOver4Lo = 0x1.1a62633145c07p-55;
inline constexpr double kTanPiOver8 = 0.41421356237309503;

/// Where the vector angle of atan2 may differ from std::atan2's (rad): lanes
/// within it of a limit (theta_max, pi) are recomputed by the scalar model.
/// Measured largest difference over 4e7 random arguments (directions over
/// the half plane at scales 1e-30..1e30, and mixed magnitudes): 4.4e-16 rad,
/// 2 ulps of the angle at most; 1e-14 leaves a margin of twenty.
inline constexpr double kAtan2Band = 1e-14;

/// atan2(y, x) for y >= 0 (or NaN), in [0, pi]: reduced to t = lo / hi in
/// [0, 1], then to |t'| <= tan(pi / 8) by t' = (lo - hi) / (lo + hi) past
/// it, atan(t') = t' + t'^3 R(t'^2) with R the degree-10 Chebyshev fit of
/// (atan(t) - t) / t^3 in t^2 over [0, tan^2(pi / 8)] (mpmath.chebyfit at 40
/// digits; its approximation error is below 1e-17 of atan there), and the
/// octant K pi / 4 +- atan(t') put back with the low part of pi / 4. NaN in,
/// NaN out; (0, 0) gives NaN (every caller's validity test rejects it).
inline V atan2_upper(V y, V x) {
  const V zero = splat(0.0), one = splat(1.0), minus_one = splat(-1.0);
  const M neg = x < zero;
  const V ax = select(neg, zero - x, x);
  const M swap = y > ax;
  const V lo = select(swap, ax, y), hi = select(swap, y, ax);
  const M big = lo > splat(kTanPiOver8) * hi;
  const V t = select(big, lo - hi, lo) / select(big, lo + hi, hi);
  const V u = t * t;
  V R = splat(-0.01917688711906226);
  for (double c :
       {0.03923165829558719, -0.0508544973794026, 0.0585814891280221, -0.06664511447381948, 0.07692183190826087,
        -0.09090904578123903, 0.11111111015256361, -0.14285714284666542, 0.1999999999999552, -0.3333333333333333}) {
    R = R * u + splat(c);
  }
  const V atan_t = t + (t * u) * R;
  // theta = K pi / 4 + sign atan(t'): K = 0, 2 or 4 by the quadrant and octant, plus sign where t' was shifted.
  const V sign = select(swap, select(neg, one, minus_one), select(neg, minus_one, one));
  const V K = select(swap, splat(2.0), select(neg, splat(4.0), zero)) + select(big, sign, zero);
  return K * splat(kPiOver4Hi) + (sign * atan_t + K * splat(kPiOver4Lo));
}

/// The rows of `lanes` (a mask of one vector's rows from X) projected again by the scalar model.
template <typename Camera>
void project_lanes_scalar(const Camera& camera, M lanes, const double* X, double* uv, bool* valid) {
  bool redo[kLanes];
  store_flags(redo, lanes);
  for (std::size_t k = 0; k < kLanes; ++k) {
    if (!redo[k]) continue;
    Vec2<double> q;
    valid[k] = camera.project(Eigen::Map<const Vec3<double>>(X + 3 * k), q);
    uv[2 * k] = q[0];
    uv[2 * k + 1] = q[1];
  }
}

/// |a| lane by lane (NaN stays NaN).
inline V abs(V a) { return select(a < splat(0.0), splat(0.0) - a, a); }

/// |a - b| <= band, lane by lane (false where either is NaN).
inline M within(V a, V b, V band) { return band >= abs(a - b); }

/// KannalaBrandt4's poly(t2) = theta_d / theta, k = k1..k4.
inline V kb4_poly(const V (&k)[4], V t2) { return splat(1.0) + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))); }

/// KannalaBrandt4::project: the near-axis series (bit for bit) where the
/// scalar model takes it, atan2_upper elsewhere, the rows within kAtan2Band
/// of theta_max by the scalar model.
inline std::size_t project(const KannalaBrandt4<double>& camera, const double* X, std::size_t n, double* uv,
                           bool* valid) {
  const auto& p = camera.params();
  const double theta_max = camera.theta_max();
  const V k[4] = {splat(p[4]), splat(p[5]), splat(p[6]), splat(p[7])};
  const V fu = splat(p[0]), fv = splat(p[1]), u0 = splat(p[2]), v0 = splat(p[3]), zero = splat(0.0), one = splat(1.0),
          inf = splat(kInfinity), nan = splat(kNaN), small2 = splat(detail::kSmallAngle * detail::kSmallAngle),
          t_max = splat(theta_max), t_max2 = splat(theta_max * theta_max), band = splat(kAtan2Band);
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    V x, y, z;
    load_rows(X + 3 * i, x, y, z);
    const V r2 = x * x + y * y;
    const M near = (z > zero) & (r2 < small2 * z * z);
    // Away from the axis: theta = atan2(r, z), g = theta / r.
    const V r = sqrt(r2), theta = atan2_upper(r, z);
    V g = theta / r, t2 = theta * theta;
    M ok = ((r > zero) | (z > zero)) & (theta < t_max) & (r < inf);
    if (any(near)) {
      // detail::atan_over_r_near_axis's g and t2 = r^2 g^2.
      const V tt = r2 / (z * z), iz = one / z;
      const V g_near = iz * (one + tt * (splat(-1.0 / 3) + tt * (splat(1.0 / 5) + tt * splat(-1.0 / 7))));
      const V t2_near = r2 * g_near * g_near;
      g = select(near, g_near, g);
      t2 = select(near, t2_near, t2);
      ok = (near & (t2_near < t_max2)) | (ok & !near);
    }
    const V Pg = kb4_poly(k, t2) * g;
    store_rows(uv + 2 * i, select(ok, fu * (Pg * x) + u0, nan), select(ok, fv * (Pg * y) + v0, nan));
    store_flags(valid + i, ok);
    const M redo = within(theta, t_max, band) & !near;
    if (any(redo)) project_lanes_scalar(camera, redo, X + 3 * i, uv + 2 * i, valid + i);
  }
  return i;
}

/// FOV::project: the near-axis series (bit for bit) where the scalar model
/// takes it, atan2_upper elsewhere, the rows whose angle lies within
/// kAtan2Band of pi (valid_off_axis's a < pi) by the scalar model.
inline std::size_t project(const FOV<double>& camera, const double* X, std::size_t n, double* uv, bool* valid) {
  const auto& p = camera.params();
  const double c = camera.c(), inv_w = camera.inv_w();
  const V c2 = splat(c * c), c_over_w = splat(c * inv_w), fu = splat(p[0]), fv = splat(p[1]), u0 = splat(p[2]),
          v0 = splat(p[3]), zero = splat(0.0), one = splat(1.0), inf = splat(kInfinity), nan = splat(kNaN),
          small2 = splat(detail::kSmallAngle * detail::kSmallAngle), pi = splat(kPi), band = splat(kAtan2Band);
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    V x, y, z;
    load_rows(X + 3 * i, x, y, z);
    const V s2 = c2 * (x * x + y * y);
    const M near = (z > zero) & (s2 < small2 * z * z);
    // Away from the axis: a = atan2(s, z), G = a / s, valid_off_axis.
    const V s = sqrt(s2), a = atan2_upper(s, z);
    V G = a / s;
    M ok = ((s > zero) | (z > zero)) & (s < inf) & (a < pi);
    if (any(near)) {
      // detail::atan_over_r_near_axis's g (here G); every such point is valid.
      const V tt = s2 / (z * z), iz = one / z;
      G = select(near, iz * (one + tt * (splat(-1.0 / 3) + tt * (splat(1.0 / 5) + tt * splat(-1.0 / 7)))), G);
      ok = near | ok;
    }
    const V g = c_over_w * G;
    store_rows(uv + 2 * i, select(ok, fu * (g * x) + u0, nan), select(ok, fv * (g * y) + v0, nan));
    store_flags(valid + i, ok);
    const M redo = within(a, pi, band) & !near;
    if (any(redo)) project_lanes_scalar(camera, redo, X + 3 * i, uv + 2 * i, valid + i);
  }
  return i;
}

/// sin(phi) and cos(phi) for phi in [0, pi] (NaN in, NaN out): reduced by
/// j pi / 2 (j = 0, 1, 2, Cody and Waite's split, the subtraction of the high
/// part exact by Sterbenz's lemma) to |r| <= pi / 4, where the Taylor series
/// to r^17 and r^16 are below 1e-19 from sin and cos.
inline void sin_cos_upper(V phi, V& sin_phi, V& cos_phi) {
  const V zero = splat(0.0), one = splat(1.0);
  const M past_1 = phi > splat(kPiOver4Hi), past_3 = phi > splat(3 * kPiOver4Hi);
  const V j = select(past_3, splat(2.0), select(past_1, one, zero));
  const V r = (phi - j * splat(2 * kPiOver4Hi)) - j * splat(2 * kPiOver4Lo);
  const V u = r * r;
  V S = splat(1.0 / 355687428096000.0), C = splat(1.0 / 20922789888000.0);  // 1 / 17!, 1 / 16!
  for (double k : {-1.0 / 1307674368000.0, 1.0 / 6227020800.0, -1.0 / 39916800.0, 1.0 / 362880.0, -1.0 / 5040.0,
                   1.0 / 120.0, -1.0 / 6.0}) {
    S = S * u + splat(k);
  }
  for (double k : {-1.0 / 87178291200.0, 1.0 / 479001600.0, -1.0 / 3628800.0, 1.0 / 40320.0, -1.0 / 720.0, 1.0 / 24.0,
                   -1.0 / 2.0}) {
    C = C * u + splat(k);
  }
  const V sin_r = r + (r * u) * S, cos_r = one + u * C;
  sin_phi = select(past_3, zero - sin_r, select(past_1, cos_r, sin_r));
  cos_phi = select(past_3, zero - cos_r, select(past_1, zero - sin_r, cos_r));
}

/// FOV::unproject: the same flag (phi^2 < pi^2) and the same series near the
/// centre, bit for bit; elsewhere sin and cos from sin_cos_upper, not bit for
/// bit (rays within kUnprojectTolerance, dispatch.hpp).
inline std::size_t unproject(const FOV<double>& camera, const double* uv, std::size_t n, double* rays, bool* valid) {
  const auto& p = camera.params();
  const double c = camera.c();
  const double w_value = p[4];
  const V w = splat(w_value), w2 = splat(w_value * w_value), cv = splat(c), fu = splat(p[0]), fv = splat(p[1]),
          u0 = splat(p[2]), v0 = splat(p[3]), one = splat(1.0), nan = splat(kNaN), pi2 = splat(kPi * kPi),
          small2 = splat(detail::kSmallAngle * detail::kSmallAngle);
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    V u, v;
    load_rows(uv + 2 * i, u, v);
    const V mx = (u - u0) / fu, my = (v - v0) / fv;
    const V phi2 = w2 * (mx * mx + my * my);
    const M ok = phi2 < pi2;
    const M centre = phi2 < small2;
    const V phi = sqrt(phi2);
    V sin_phi, cos_phi;
    sin_cos_upper(phi, sin_phi, cos_phi);
    V sinc = sin_phi / phi;
    if (any(centre)) {
      // detail::sinc_cos's series in phi^2.
      const V t2 = phi2;
      sinc = select(centre, one + t2 * (splat(-1.0 / 6) + t2 * (splat(1.0 / 120) + t2 * splat(-1.0 / 5040))), sinc);
      cos_phi =
          select(centre,
                 one + t2 * (splat(-0.5) + t2 * (splat(1.0 / 24) + t2 * (splat(-1.0 / 720) + t2 * splat(1.0 / 40320)))),
                 cos_phi);
    }
    // q = (w sinc(phi) m, c cos(phi)), then detail::normalized.
    const V ws = w * sinc;
    const V qx = ws * mx, qy = ws * my, qz = cv * cos_phi;
    const V norm = select(ok, sqrt(qx * qx + qy * qy + qz * qz), nan);
    store_rows(rays + 3 * i, qx / norm, qy / norm, qz / norm);
    store_flags(valid + i, ok);
  }
  return i;
}

/// The rows of `lanes` (a mask of one vector's rows from uv) unprojected again by the scalar model.
template <typename Camera>
void unproject_lanes_scalar(const Camera& camera, M lanes, const double* uv, double* rays, bool* valid) {
  bool redo[kLanes];
  store_flags(redo, lanes);
  for (std::size_t k = 0; k < kLanes; ++k) {
    if (!redo[k]) continue;
    Vec3<double> r;
    valid[k] = camera.unproject(Eigen::Map<const Vec2<double>>(uv + 2 * k), r);
    Eigen::Map<Vec3<double>>(rays + 3 * k) = r;
  }
}

/// detail::normalized_tolerance<double>(f, scale) lane by lane, given tol_f = kUnprojectTolerancePx / f.
inline V normalized_tolerance(V tol_f, V scale) {
  const V tol_s = splat(8 * std::numeric_limits<double>::epsilon()) * (splat(1.0) + scale);
  return select(tol_f < tol_s, tol_s, tol_f);  // std::max(tol_f, tol_s)
}

/// KannalaBrandt4's theta_d_of and d_theta_d_of (Estrin's form, in its order) of theta, k = k1..k4.
inline void kb4_theta_d(const V (&k)[4], V theta, V& f, V& df) {
  const V one = splat(1.0), t2 = theta * theta, t4 = t2 * t2;
  f = theta * ((one + k[0] * t2) + t4 * ((k[1] + k[2] * t2) + t4 * k[3]));
  df = (one + splat(3.0) * k[0] * t2) + t4 * ((splat(5.0) * k[1] + splat(7.0) * k[2] * t2) + t4 * (splat(9.0) * k[3]));
}

/// detail::solve_increasing for KB4's theta_d(theta) = target on (0, hi),
/// lane by lane from the first guess x, for the lanes of `active`: the same
/// steps, bracket, stopping rule and iteration cap, each lane stopping at its
/// own iteration (the others' updates masked). Its log-space steps (std::exp
/// and std::log, taken far from the root) are computed lane by lane by the
/// same scalar expression. Returns the lanes that converged; x holds theta.
inline M kb4_solve(const V (&k)[4], V target, V hi_value, V tol, M active, V& x) {
  const V zero = splat(0.0), half = splat(0.5), inf = splat(kInfinity),
          half_target = splat(detail::kSolveIncreasingPlainStepResidual) * target,
          width_k = splat(4 * std::numeric_limits<double>::epsilon());
  V lo = zero, hi = hi_value, previous_error = inf, f, df;
  x = select((x > lo) & (hi > x), x, half * hi);  // lo = 0: the middle of (0, hi)
  M converged = active & !active;                 // no lane yet
  for (int it = 0; it < detail::kSolveIncreasingMaxIterations && any(active); ++it) {
    kb4_theta_d(k, x, f, df);
    const V residual = f - target, error = abs(residual);
    const M done = active & (tol >= error);
    converged = converged | done;
    active = active & !done;
    const M above = residual > zero;
    hi = select(active & above, x, hi);
    lo = select(active & !above, x, lo);
    const M plain = (error < half_target) & (error < previous_error);
    previous_error = select(active, error, previous_error);
    V next = x - residual / df;
    const M log_step = active & !plain;
    if (any(log_step)) {
      double xs[kLanes], fs[kLanes], dfs[kLanes], ts[kLanes], nexts[kLanes];
      bool lanes[kLanes];
      store(xs, x);
      store(fs, f);
      store(dfs, df);
      store(ts, target);
      store(nexts, next);
      store_flags(lanes, log_step);
      for (std::size_t j = 0; j < kLanes; ++j) {
        if (lanes[j]) nexts[j] = xs[j] * std::exp(-std::log(fs[j] / ts[j]) * fs[j] / (xs[j] * dfs[j]));
      }
      next = load(nexts);
    }
    const V bisect = select(lo > zero, sqrt(lo * hi), half * hi);
    x = select(active, select((next > lo) & (hi > next), next, bisect), x);
    // The bracket collapsed: the scalar solver's last evaluation decides.
    const M collapsed = active & (width_k * hi >= hi - lo);
    if (any(collapsed)) {
      kb4_theta_d(k, x, f, df);
      converged = converged | (collapsed & (tol >= abs(f - target)));
      active = active & !collapsed;
    }
  }
  if (any(active)) {  // the iteration cap: as the bracket's collapse
    kb4_theta_d(k, x, f, df);
    converged = converged | (active & (tol >= abs(f - target)));
  }
  return converged;
}

/// KannalaBrandt4::unproject: near the axis its Newton steps on theta^2 and
/// series, bit for bit; elsewhere its solve of theta_d(theta) = |m| by
/// kb4_solve, the same iterations on every lane, so that theta and the valid
/// flags are the scalar model's bit for bit, and the ray from sin_cos_upper
/// (within kUnprojectTolerance, dispatch.hpp).
inline std::size_t unproject(const KannalaBrandt4<double>& camera, const double* uv, std::size_t n, double* rays,
                             bool* valid) {
  const auto& p = camera.params();
  const std::array<double, 4>& e = camera.inverse_series();
  const double theta_d_max = camera.theta_d_max();
  const V k[4] = {splat(p[4]), splat(p[5]), splat(p[6]), splat(p[7])};
  const V fu = splat(p[0]), fv = splat(p[1]), u0 = splat(p[2]), v0 = splat(p[3]), one = splat(1.0), nan = splat(kNaN),
          small2 = splat(detail::kSmallAngle * detail::kSmallAngle), td_max = splat(theta_d_max),
          td_max2 = splat(theta_d_max * theta_d_max), e0 = splat(e[0]), e1 = splat(e[1]), e2 = splat(e[2]),
          e3 = splat(e[3]), t_max = splat(camera.theta_max()), half = splat(0.5),
          tol_f = splat(detail::kUnprojectTolerancePx / std::max(p[0], p[1]));
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    V u, v;
    load_rows(uv + 2 * i, u, v);
    const V mx = (u - u0) / fu, my = (v - v0) / fv;
    const V td2 = mx * mx + my * my;
    const M near = td2 < small2;
    // Away from the axis: theta from solve_theta, s = sin(theta) / theta_d.
    const V theta_d = sqrt(td2), inv_theta_d = one / theta_d;
    const V tol = normalized_tolerance(tol_f, theta_d);
    const V td4 = td2 * td2;
    V theta = theta_d * ((one + e0 * td2) + td4 * ((e1 + e2 * td2) + td4 * e3));
    M ok = kb4_solve(k, theta_d, t_max, half * tol, (theta_d < td_max) & !near, theta);
    V sin_theta, cos_theta;
    sin_cos_upper(theta, sin_theta, cos_theta);
    V s = sin_theta * inv_theta_d;
    if (any(near)) {
      // Newton on t2 P(t2)^2 = td2 from t2 = td2, then detail::sinc_cos's series and s = sinc / P.
      V t2 = td2;
      for (int it = 0; it < KannalaBrandt4<double>::kNearAxisNewtonSteps; ++it) {
        const V P = kb4_poly(k, t2);
        const V Q = splat(2.0) * k[0] +
                    t2 * (splat(4.0) * k[1] + t2 * (splat(6.0) * k[2] + t2 * splat(8.0) * k[3]));  // P' / theta
        t2 = t2 - (t2 * P * P - td2) / (P * P + t2 * P * Q);
      }
      const V sinc = one + t2 * (splat(-1.0 / 6) + t2 * (splat(1.0 / 120) + t2 * splat(-1.0 / 5040)));
      const V cos_near =
          one + t2 * (splat(-0.5) + t2 * (splat(1.0 / 24) + t2 * (splat(-1.0 / 720) + t2 * splat(1.0 / 40320))));
      s = select(near, sinc / kb4_poly(k, t2), s);
      cos_theta = select(near, cos_near, cos_theta);
      ok = (near & (td2 < td_max2)) | (ok & !near);
    }
    s = select(ok, s, nan);
    store_rows(rays + 3 * i, s * mx, s * my, select(ok, cos_theta, nan));
    store_flags(valid + i, ok);
  }
  return i;
}

/// RadialTangential::undistort_pixel's tolerance and first path
/// (newton_from_series) lane by lane, from md = K^-1 p: the same first guess,
/// Newton steps, give-up tests and step cap, each lane stopping at its own
/// step; bit for bit. Returns the lanes where that path converged (m in mx,
/// my); on the others the scalar model gives up on it too and takes its
/// robust path (or |md| overflowed), so the caller hands them to the scalar
/// model.
inline M undistort_from_series(const detail::RadialTangential<double>& distortion, const V (&c)[8], V tol_f, V mdx,
                               V mdy, V& mx, V& my) {
  const V one = splat(1.0), fold_r2 = splat(distortion.fold_r2()), e0 = splat(distortion.inverse_series()[0]),
          e1 = splat(distortion.inverse_series()[1]);
  const V s = mdx * mdx + mdy * mdy;
  const V norm = sqrt(s);  // norm_of: where it is not finite, hypot (those lanes go to the scalar model)
  const V tol = normalized_tolerance(tol_f, norm), tol2 = tol * tol;
  const V scale = one + s * (e0 + s * e1);
  mx = mdx * scale;
  my = mdy * scale;
  M active = (norm < splat(kInfinity)) & (mx * mx + my * my < fold_r2), converged = active & !active;
  V previous_error2 = splat(kInfinity);
  for (int it = 0; it < detail::RadialTangential<double>::kSeriesNewtonSteps && any(active); ++it) {
    V fx, fy;
    DistortionJacobian J;
    distort(c, mx, my, fx, fy, &J);
    const V ex = fx - mdx, ey = fy - mdy, error2 = ex * ex + ey * ey;
    active = active & (error2 < previous_error2);
    previous_error2 = error2;
    // m - J^-1 (ex, ey) by Cramer's rule.
    const V inv_det = one / (J.j00 * J.j11 - J.j01 * J.j01);
    const V x = mx - (J.j11 * ex - J.j01 * ey) * inv_det;
    const V y = my - (J.j00 * ey - J.j01 * ex) * inv_det;
    active = active & (x * x + y * y < fold_r2);
    mx = select(active, x, mx);
    my = select(active, y, my);
    const M done = active & (tol2 >= error2);
    converged = converged | done;
    active = active & !done;
  }
  return converged;
}

/// Pinhole::unproject: undistort_from_series, then the ray (m, 1) / |(m, 1)|
/// (detail::normalized), bit for bit; the rows where the series path gives
/// up by the scalar model.
inline std::size_t unproject(const Pinhole<double>& camera, const double* uv, std::size_t n, double* rays,
                             bool* valid) {
  const auto& p = camera.params();
  V c[8];
  distortion_coeffs(camera, c);
  const V fu = splat(p[0]), fv = splat(p[1]), u0 = splat(p[2]), v0 = splat(p[3]), one = splat(1.0), nan = splat(kNaN),
          tol_f = splat(detail::kUnprojectTolerancePx / std::max(p[0], p[1]));
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    V u, v, mx, my;
    load_rows(uv + 2 * i, u, v);
    const M ok = undistort_from_series(camera.distortion(), c, tol_f, (u - u0) / fu, (v - v0) / fv, mx, my);
    const V norm = select(ok, sqrt(mx * mx + my * my + one), nan);  // (m, 1).squaredNorm(): 1 * 1 is exact
    store_rows(rays + 3 * i, mx / norm, my / norm, one / norm);
    store_flags(valid + i, ok);
    if (any(!ok)) unproject_lanes_scalar(camera, !ok, uv + 2 * i, rays + 3 * i, valid + i);
  }
  return i;
}

/// UCMD::unproject: undistort_from_series, then the unit UCM's lift
/// (ucm_lift after its K^-1, (m - 0) / 1), bit for bit; the rows where the
/// series path gives up by the scalar model.
inline std::size_t unproject(const UCMD<double>& camera, const double* uv, std::size_t n, double* rays, bool* valid) {
  const auto& p = camera.params();
  V c[8];
  distortion_coeffs(camera, c);
  const double xi_value = p[4];
  const V fu = splat(p[0]), fv = splat(p[1]), u0 = splat(p[2]), v0 = splat(p[3]), zero = splat(0.0), one = splat(1.0),
          nan = splat(kNaN), xi = splat(xi_value), disc_k = splat(1.0 - xi_value * xi_value),
          tol_f = splat(detail::kUnprojectTolerancePx / std::max(p[0], p[1]));
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    V u, v, mx, my;
    load_rows(uv + 2 * i, u, v);
    const M undistorted = undistort_from_series(camera.distortion(), c, tol_f, (u - u0) / fu, (v - v0) / fv, mx, my);
    V rx, ry, rz;
    const M ok = ucm_lift(xi, disc_k, (mx - zero) / one, (my - zero) / one, rx, ry, rz) & undistorted;
    store_rows(rays + 3 * i, select(ok, rx, nan), select(ok, ry, nan), select(ok, rz, nan));
    store_flags(valid + i, ok);
    if (any(!undistorted)) unproject_lanes_scalar(camera, !undistorted, uv + 2 * i, rays + 3 * i, valid + i);
  }
  return i;
}
