// conica/types.hpp — the fixed-size types every model shares, and the few
// scalar helpers that let one template serve double, float and ceres::Jet.
//
// Layout contract (docs/conventions.md): Jacobians are row-major so that a
// numpy array of shape (..., 2, 3) maps onto them without a copy.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <type_traits>

namespace conica {

/// +infinity, for parameter bounds.
inline constexpr double kInf = std::numeric_limits<double>::infinity();
/// pi to double precision.
inline constexpr double kPi = 3.14159265358979323846;

template <typename S>
using Vec2 = Eigen::Matrix<S, 2, 1>;
template <typename S>
using Vec3 = Eigen::Matrix<S, 3, 1>;
template <typename S>
using Mat22 = Eigen::Matrix<S, 2, 2, Eigen::RowMajor>;
template <typename S>
using Mat23 = Eigen::Matrix<S, 2, 3, Eigen::RowMajor>;
template <typename S>
using Mat32 = Eigen::Matrix<S, 3, 2, Eigen::RowMajor>;
template <typename S, int N>
using Mat2N = Eigen::Matrix<S, 2, N, Eigen::RowMajor>;
template <typename S, int N>
using VecN = Eigen::Matrix<S, N, 1>;

namespace detail {

/// The value of a scalar without its derivative part: `x` for arithmetic
/// types, `x.a` for ceres::Jet. Used only for decisions that are not
/// differentiated (branch choice, convergence tests, precomputed limits).
template <typename S>
double scalar_part(const S& x) {
  if constexpr (std::is_arithmetic_v<S>) {
    return static_cast<double>(x);
  } else {
    return static_cast<double>(x.a);
  }
}

template <typename S>
S quiet_nan() {
  return S(std::numeric_limits<double>::quiet_NaN());
}

/// Whether the value of x is neither infinite nor NaN (the models' test for
/// non-finite input, docs/conventions.md).
template <typename S>
bool is_finite(const S& x) {
  return std::isfinite(scalar_part(x));
}

/// Normalises p and, when asked, gives d(p/|p|)/dp = (I - n n^T) / |p|.
template <typename S>
Vec3<S> normalized(const Vec3<S>& p, Eigen::Matrix<S, 3, 3>* d_n_d_p) {
  using std::sqrt;
  const S norm = sqrt(p.squaredNorm());
  const Vec3<S> n = p / norm;
  if (d_n_d_p) {
    *d_n_d_p = (Eigen::Matrix<S, 3, 3>::Identity() - n * n.transpose()) / norm;
  }
  return n;
}

}  // namespace detail
}  // namespace conica
