// conica/batch/kernels.inc — the batch kernels of the models with closed
// forms (EUCM, UCM and Double Sphere both ways; UCM-D and pinhole
// projection), written once over the vector type V (kLanes doubles), its mask
// M and the row loads and stores of the including ISA header (avx512.hpp,
// avx2.hpp, neon.hpp), which includes this file inside its namespace; no
// include guard.
//
// Each kernel does the leading rows of a batch, n rounded down to a multiple
// of kLanes, and returns how many; the caller runs the scalar model on the
// rest. Every operation is the scalar model's (conica/models/*.hpp) in its
// order (IEEE division and square root, no fused multiply-add), so that the
// pixels, rays and valid flags are the scalar model's bit for bit, and every
// output of an invalid row is NaN as the scalar model writes it.

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// EUCM::project (eq. 11, 20 and the fold of valid_given_eta).
inline std::size_t project(const EUCM<double>& camera, const double* X, std::size_t n, double* uv, bool* valid) {
  const auto& p = camera.params();
  const double alpha = p[4], beta = p[5];
  const bool fold = alpha > 0.5;  // valid_given_eta's second test
  const V a = splat(alpha), b = splat(beta), g = splat(1.0 - alpha), fu = splat(p[0]), fv = splat(p[1]),
          u0 = splat(p[2]), v0 = splat(p[3]), zero = splat(0.0), inf = splat(kInfinity), nan = splat(kNaN),
          c_z = splat(2.0 * alpha - 1.0), c_eta = splat(alpha - 1.0);
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    V x, y, z;
    load_rows(X + 3 * i, x, y, z);
    const V rho = sqrt(b * (x * x + y * y) + z * z);  // eq. 11
    const V eta = a * rho + g * z;                    // eq. 20
    M ok = (eta > zero) & (eta < inf);
    if (fold) ok = ok & (z * c_z >= c_eta * eta);
    store_rows(uv + 2 * i, select(ok, fu * (x / eta) + u0, nan), select(ok, fv * (y / eta) + v0, nan));
    store_flags(valid + i, ok);
  }
  return i;
}

/// EUCM::unproject (eq. 37-39 by detail::eucm_surface, then the normalisation).
inline std::size_t unproject(const EUCM<double>& camera, const double* uv, std::size_t n, double* rays, bool* valid) {
  const auto& p = camera.params();
  const double alpha = p[4], beta = p[5];
  const V a = splat(alpha), one = splat(1.0), zero = splat(0.0), inf = splat(kInfinity), nan = splat(kNaN),
          disc_k = splat((2.0 * alpha - 1.0) * beta), num_k = splat(alpha * alpha * beta), u0 = splat(p[2]),
          v0 = splat(p[3]), inv_fu = splat(1.0 / p[0]), inv_fv = splat(1.0 / p[1]);
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    V u, v;
    load_rows(uv + 2 * i, u, v);
    const V mx = (u - u0) * inv_fu, my = (v - v0) * inv_fv;
    const V r2 = mx * mx + my * my;
    const V disc = one - disc_k * r2;  // eq. 38
    const M ok = (disc >= zero) & (r2 < inf);
    const V num = one - num_k * r2;  // eq. 37
    const V den = a * sqrt(disc) + one - a;
    // The ray through (den mx, den my, num), or (mx, my, 0) / |m| where den = 0 (alpha = 1 on the eq. 39 boundary).
    const M lifted = den > zero;
    const V qx = select(lifted, den * mx, mx), qy = select(lifted, den * my, my), qz = select(lifted, num, zero);
    const V scale = select(ok, one / sqrt(qx * qx + qy * qy + qz * qz), nan);
    V rx = qx * scale, ry = qy * scale;
    const V rz = qz * scale;
    const M flat = ok & !lifted;
    if (any(flat)) {
      const V norm_m = sqrt(r2);
      rx = select(flat, mx / norm_m, rx);
      ry = select(flat, my / norm_m, ry);
    }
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

/// UCM::unproject (the lift onto the unit sphere).
inline std::size_t unproject(const UCM<double>& camera, const double* uv, std::size_t n, double* rays, bool* valid) {
  const auto& p = camera.params();
  const double xi_value = p[4];
  const V xi = splat(xi_value), disc_k = splat(1.0 - xi_value * xi_value), one = splat(1.0), zero = splat(0.0),
          inf = splat(kInfinity), nan = splat(kNaN), fu = splat(p[0]), fv = splat(p[1]), u0 = splat(p[2]),
          v0 = splat(p[3]);
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    V u, v;
    load_rows(uv + 2 * i, u, v);
    const V mx = (u - u0) / fu, my = (v - v0) / fv;
    const V r2 = mx * mx + my * my;
    const V disc = one + disc_k * r2;
    const M ok = (disc >= zero) & (r2 < inf);
    const V k = select(ok, (xi + sqrt(disc)) / (one + r2), nan);
    store_rows(rays + 3 * i, k * mx, k * my, k - xi);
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

/// detail::RadialTangential::distort_with (eq. 5, 7) of the points (x, y) on
/// the normalised plane, coefficients c in its order k1..k6, p1, p2.
inline void distort(const V (&c)[8], V x, V y, V& mdx, V& mdy) {
  const V one = splat(1.0), two = splat(2.0), &p1 = c[6], &p2 = c[7];
  const V r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const V num = one + c[0] * r2 + c[1] * r4 + c[2] * r6;
  const V den = one + c[3] * r2 + c[4] * r4 + c[5] * r6;
  const V D = num * (one / den);
  mdx = x * D + two * p1 * x * y + p2 * (r2 + two * x * x);
  mdy = y * D + p1 * (r2 + two * y * y) + two * p2 * x * y;
}

/// Pinhole::project (eq. 3-5 and its valid); its unprojection is iterative and stays scalar.
inline std::size_t project(const Pinhole<double>& camera, const double* X, std::size_t n, double* uv, bool* valid) {
  const auto& p = camera.params();
  // Pinhole's kCoeffOfParam: params k1 k2 p1 p2 k3 k4 k5 k6 into k1..k6, p1, p2.
  const V c[8] = {splat(p[4]),  splat(p[5]),  splat(p[8]), splat(p[9]),
                  splat(p[10]), splat(p[11]), splat(p[6]), splat(p[7])};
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

/// UCMD::project (eq. 6 on the unit UCM, then eq. 7-8); its unprojection is iterative and stays scalar.
inline std::size_t project(const UCMD<double>& camera, const double* X, std::size_t n, double* uv, bool* valid) {
  const auto& p = camera.params();
  const double xi_value = p[4];
  const bool fold = !(xi_value <= 1.0);  // UCM::valid_given_rho's second test
  // UCMD's kCoeffOfParam: params k1 k2 k3 k4 k5 into k1, k2, k3 and the tangential p1, p2; k4..k6 of eq. 5 are 0.
  const V zero = splat(0.0), one = splat(1.0);
  const V c[8] = {splat(p[5]), splat(p[6]), splat(p[7]), zero, zero, zero, splat(p[8]), splat(p[9])};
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
