// conica/models/detail/intrinsics.hpp — the part every model shares: the
// projection matrix K of eq. 2 (fu, fv, u0, v0 are always params 0..3) and the
// checks of the parameter domain that every model makes.
#pragma once

#include <array>
#include <cmath>
#include <sstream>
#include <string>

#include "conica/types.hpp"

namespace conica::detail {

/// p = K m (eq. 2, 8): pixel from a point m on the normalised plane z = 1.
template <typename S, int N>
Vec2<S> pixel_from_normalized(const VecN<S, N>& params, const Vec2<S>& m) {
  return {params[0] * m[0] + params[2], params[1] * m[1] + params[3]};
}

/// m = K^-1 p.
template <typename S, int N>
Vec2<S> normalized_from_pixel(const VecN<S, N>& params, const Vec2<S>& uv) {
  return {(uv[0] - params[2]) / params[0], (uv[1] - params[3]) / params[1]};
}

/// d_uv_d_X = diag(fu, fv) d_m_d_X.
template <typename S, int N>
Mat23<S> scale_by_focal(const VecN<S, N>& params, const Mat23<S>& d_m_d_X) {
  Mat23<S> d_uv_d_X;
  d_uv_d_X.row(0) = params[0] * d_m_d_X.row(0);
  d_uv_d_X.row(1) = params[1] * d_m_d_X.row(1);
  return d_uv_d_X;
}

/// Fills the columns of fu, fv, u0, v0 and scales the model's own columns
/// (given as d_m_d_shape, the derivative of m) by the focal lengths.
template <typename S, int N>
void fill_d_uv_d_params(const VecN<S, N>& params, const Vec2<S>& m, const Eigen::Matrix<S, 2, N - 4>& d_m_d_shape,
                        Mat2N<S, N>& d_uv_d_params) {
  d_uv_d_params.template leftCols<4>() << m[0], S(0), S(1), S(0),  //
      S(0), m[1], S(0), S(1);
  d_uv_d_params.row(0).template rightCols<N - 4>() = params[0] * d_m_d_shape.row(0);
  d_uv_d_params.row(1).template rightCols<N - 4>() = params[1] * d_m_d_shape.row(1);
}

/// fu fv u0 v0 of a solved EUCM camera (eq. 11's K) followed by `shape`: the
/// seed of a fit of a model whose focal length means what EUCM's does on the
/// optical axis (m = (x, y) / z to first order there).
template <int N>
VecN<double, N> eucm_intrinsics_and(const VecN<double, 6>& eucm, const std::array<double, N - 4>& shape) {
  VecN<double, N> out;
  out.template head<4>() = eucm.head<4>();
  for (int i = 0; i < N - 4; ++i) out[4 + i] = shape[i];
  return out;
}

/// Every value finite, fu > 0 and fv > 0. Writes the first problem to *why.
template <typename S, int N, typename Names>
bool check_common_params(const VecN<S, N>& params, const Names& names, std::string* why) {
  for (int i = 0; i < N; ++i) {
    if (!is_finite(params[i])) {
      if (why) *why = std::string(names[i]) + " is not a finite number";
      return false;
    }
  }
  for (int i = 0; i < 2; ++i) {
    if (!(scalar_part(params[i]) > 0.0)) {
      if (why) *why = std::string(names[i]) + " must be > 0";
      return false;
    }
  }
  return true;
}

/// Writes "NAME = VALUE must be RULE" to *why and returns false.
inline bool domain_error(std::string* why, const char* name, double value, const char* rule) {
  if (why) {
    std::ostringstream s;
    s.precision(17);
    s << name << " = " << value << " must be " << rule;
    *why = s.str();
  }
  return false;
}

}  // namespace conica::detail
