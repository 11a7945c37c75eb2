// conica/batch/dispatch.hpp — one model's batch rows by the vector kernels
// of an instruction set (avx512.hpp, avx2.hpp, neon.hpp) where the model has
// them, and by its scalar project / unproject for the rest.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <type_traits>

#include "conica/batch/avx2.hpp"
#include "conica/batch/avx512.hpp"
#include "conica/batch/isa.hpp"
#include "conica/batch/neon.hpp"
#include "conica/models/double_sphere.hpp"
#include "conica/models/eucm.hpp"
#include "conica/models/eucmt.hpp"
#include "conica/models/fov.hpp"
#include "conica/models/kannala_brandt.hpp"
#include "conica/models/pinhole.hpp"
#include "conica/models/ucm.hpp"
#include "conica/models/ucmd.hpp"
#include "conica/types.hpp"

namespace conica::batch_detail {

/// Whether kernels.inc has a vector unprojection of Camera: the closed-form
/// models EUCM, EUCMT, UCM, Double Sphere and FOV, and the iterative KB4,
/// UCM-D and pinhole (their Newton solves lane by lane). EUCM-spline has none
/// and runs its scalar code on every row.
template <typename Camera>
inline constexpr bool kHasUnprojectKernels =
    std::is_same_v<Camera, EUCM<double>> || std::is_same_v<Camera, EUCMT<double>> ||
    std::is_same_v<Camera, UCM<double>> || std::is_same_v<Camera, DoubleSphere<double>> ||
    std::is_same_v<Camera, FOV<double>> || std::is_same_v<Camera, KannalaBrandt4<double>> ||
    std::is_same_v<Camera, UCMD<double>> || std::is_same_v<Camera, Pinhole<double>>;

/// Whether kernels.inc has a vector projection of Camera: the same models
/// (KB4 and FOV with a vector atan2).
template <typename Camera>
inline constexpr bool kHasProjectKernels = kHasUnprojectKernels<Camera>;

/// How far a vector projection's pixels may lie from the scalar model's: each
/// coordinate within kProjectTolerance (max(fu, fv) + |u|), u the scalar
/// model's coordinate; 0 where the kernel is the scalar model bit for bit
/// (EUCMT both ways, for one, measured over 2e6 random points and 2e6 random
/// pixels on each of its seven test cameras, AVX2, AVX-512 and NEON (under
/// qemu): no bit of a pixel, ray or valid flag differs; docs/benchmarks.md).
/// KB4's and FOV's angles come from a vector atan2 (kernels.inc,
/// atan2_upper): the largest difference measured over 2e6 random points on
/// each of the five test cameras of each model was 1.1e-15 (max(fu, fv) + |u|)
/// (6.8e-13 px; docs/benchmarks.md), so the bound leaves a margin of nine.
/// The valid flags are the scalar model's in every case.
template <typename Camera>
inline constexpr double kProjectTolerance = 0.0;
template <>
inline constexpr double kProjectTolerance<KannalaBrandt4<double>> = 1e-14;
template <>
inline constexpr double kProjectTolerance<FOV<double>> = 1e-14;

/// How far a vector unprojection's unit rays may lie from the scalar model's,
/// each coordinate; 0 where bit for bit. FOV's and KB4's sin and cos come from
/// vector polynomials (kernels.inc, sin_cos_upper): the largest difference
/// measured over 2e6 pixels on each of the five test cameras was 4.4e-16 for
/// FOV (two ulps of 1) and 2.2e-16 for KB4 (its theta is the scalar model's
/// bit for bit; a quarter of the pixels within 1e-6 of the rim theta_d_max,
/// AVX2 and AVX-512 alike; docs/benchmarks.md), so the bounds leave margins of
/// nine. The valid flags are the scalar model's in every case.
template <typename Camera>
inline constexpr double kUnprojectTolerance = 0.0;
template <>
inline constexpr double kUnprojectTolerance<FOV<double>> = 4e-15;
template <>
inline constexpr double kUnprojectTolerance<KannalaBrandt4<double>> = 2e-15;

/// Whether either direction of Camera has vector kernels.
template <typename Camera>
inline constexpr bool kHasKernels = kHasProjectKernels<Camera> || kHasUnprojectKernels<Camera>;

/// How many leading rows of X (n x 3) the kernel of `isa` projected (0 where
/// the model or the ISA has none).
template <typename Camera>
std::size_t project_vector(BatchIsa isa, const Camera& camera, const double* X, std::size_t n, double* uv,
                           bool* valid) {
  if constexpr (kHasProjectKernels<Camera>) {
    switch (isa) {
#if defined(CONICA_BATCH_X86)
      case BatchIsa::avx512:
        return avx512::project(camera, X, n, uv, valid);
      case BatchIsa::avx2:
        return avx2::project(camera, X, n, uv, valid);
#endif
#if defined(CONICA_BATCH_NEON)
      case BatchIsa::neon:
        return neon::project(camera, X, n, uv, valid);
#endif
      default:
        break;
    }
  }
  return 0;
}

/// How many leading rows of uv (n x 2) the kernel of `isa` unprojected.
template <typename Camera>
std::size_t unproject_vector(BatchIsa isa, const Camera& camera, const double* uv, std::size_t n, double* rays,
                             bool* valid) {
  if constexpr (kHasUnprojectKernels<Camera>) {
    switch (isa) {
#if defined(CONICA_BATCH_X86)
      case BatchIsa::avx512:
        return avx512::unproject(camera, uv, n, rays, valid);
      case BatchIsa::avx2:
        return avx2::unproject(camera, uv, n, rays, valid);
#endif
#if defined(CONICA_BATCH_NEON)
      case BatchIsa::neon:
        return neon::unproject(camera, uv, n, rays, valid);
#endif
      default:
        break;
    }
  }
  return 0;
}

/// The scalar model's project over n rows.
template <typename Camera>
void project_scalar(const Camera& camera, const double* X, std::size_t n, double* uv, bool* valid) {
  for (std::size_t i = 0; i < n; ++i) {
    Vec2<double> q;
    valid[i] = camera.project(Eigen::Map<const Vec3<double>>(X + 3 * i), q);
    uv[2 * i] = q[0];
    uv[2 * i + 1] = q[1];
  }
}

/// The scalar model's unproject over n rows.
template <typename Camera>
void unproject_scalar(const Camera& camera, const double* uv, std::size_t n, double* rays, bool* valid) {
  for (std::size_t i = 0; i < n; ++i) {
    Vec3<double> r;
    valid[i] = camera.unproject(Eigen::Map<const Vec2<double>>(uv + 2 * i), r);
    Eigen::Map<Vec3<double>>(rays + 3 * i) = r;
  }
}

}  // namespace conica::batch_detail
