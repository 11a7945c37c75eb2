// conica._core — the nanobind extension. Every registered model becomes a
// class with batch project / unproject over contiguous float64 arrays; the
// loops (conica/batch.hpp) run in C++ without the GIL. The Python package (src/conica/models.py)
// gives these classes their user-facing shape checks and keyword constructors.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "batch_arrays.hpp"
#include "conica/conica.hpp"

namespace nb = nanobind;
using conica::Mat23;
using conica::Mat2N;
using conica::Mat32;
using conica::parallel_rows;
using conica::Vec2;
using conica::Vec3;
using conica_python::Out2;
using conica_python::Out3;
using conica_python::OutMask;
using conica_python::Pixels;
using conica_python::Points3;
using conica_python::require_rows;

namespace {

using Out23 = nb::ndarray<double, nb::shape<-1, 2, 3>, nb::c_contig, nb::device::cpu>;
using Out32 = nb::ndarray<double, nb::shape<-1, 3, 2>, nb::c_contig, nb::device::cpu>;
using Out2N = nb::ndarray<double, nb::shape<-1, 2, -1>, nb::c_contig, nb::device::cpu>;
using ParamVector = nb::ndarray<const double, nb::shape<-1>, nb::c_contig, nb::device::cpu>;

template <typename Camera>
typename Camera::Params to_params(const ParamVector& p) {
  if (p.shape(0) != static_cast<size_t>(Camera::kNumParams)) {
    throw nb::value_error((std::string(Camera::kName) + " takes " + std::to_string(Camera::kNumParams) +
                           " parameters, got " + std::to_string(p.shape(0)))
                              .c_str());
  }
  typename Camera::Params out;
  for (int i = 0; i < Camera::kNumParams; ++i) out[i] = p(i);
  return out;
}

// Model-specific limits, exposed where a model has them.
template <typename T, typename = void>
struct HasThetaMax : std::false_type {};
template <typename T>
struct HasThetaMax<T, std::void_t<decltype(std::declval<T>().theta_max())>> : std::true_type {};
template <typename T, typename = void>
struct HasFoldR2 : std::false_type {};
template <typename T>
struct HasFoldR2<T, std::void_t<decltype(std::declval<T>().fold_r2())>> : std::true_type {};

template <typename Camera>
void bind_model(nb::module_& m, int id) {
  constexpr int N = Camera::kNumParams;
  std::vector<std::string> names(Camera::kParamNames.begin(), Camera::kParamNames.end());

  nb::class_<Camera> cls(m, Camera::kClassName);
  cls.attr("name") = Camera::kName;
  cls.attr("id") = id;
  cls.attr("param_names") = nb::tuple(nb::cast(names));
  cls.attr("lower_bounds") =
      nb::tuple(nb::cast(std::vector<double>(Camera::kLowerBounds.begin(), Camera::kLowerBounds.end())));
  cls.attr("upper_bounds") =
      nb::tuple(nb::cast(std::vector<double>(Camera::kUpperBounds.begin(), Camera::kUpperBounds.end())));
  cls.attr("neutral_shape") =
      nb::tuple(nb::cast(std::vector<double>(Camera::kNeutralShape.begin(), Camera::kNeutralShape.end())));
  cls.attr("default_fixed") =
      nb::tuple(nb::cast(std::vector<std::string>(Camera::kDefaultFixed.begin(), Camera::kDefaultFixed.end())));
  cls.attr("held_if_unobservable") = nb::tuple(
      nb::cast(std::vector<std::string>(Camera::kHeldIfUnobservable.begin(), Camera::kHeldIfUnobservable.end())));
  cls.attr("max_fit_angle") = Camera::kMaxFitAngle;

  cls.def(
      "__init__",
      [](Camera* self, const ParamVector& p) {
        const auto params = to_params<Camera>(p);
        std::string why;
        if (!Camera::params_valid(params, &why)) throw nb::value_error(why.c_str());
        new (self) Camera(params);
      },
      nb::arg("params"));

  cls.def_static(
      "check_params",
      [](const ParamVector& p) {
        std::string why;
        Camera::params_valid(to_params<Camera>(p), &why);
        return why;
      },
      nb::arg("params"), "The first problem with params, or '' where they are in the model's domain.");

  cls.def_static(
      "seed_from_eucm",
      [](const ParamVector& eucm) {
        const auto p = Camera::seed_from_eucm(to_params<conica::EUCM<double>>(eucm));
        return std::vector<double>(p.data(), p.data() + N);
      },
      nb::arg("eucm_params"), "The start of a fit of this model to the EUCM camera with eucm_params.");

  cls.def_prop_ro("params", [](const Camera& c) {
    std::vector<double> v(c.params().data(), c.params().data() + N);
    return v;
  });

  if constexpr (HasThetaMax<Camera>::value) cls.def_prop_ro("theta_max", &Camera::theta_max);
  if constexpr (HasFoldR2<Camera>::value) cls.def_prop_ro("fold_r2", &Camera::fold_r2);
  if constexpr (conica::HasPrior<Camera>::value) {
    cls.def_static(
        "prior_jacobian",
        [] {
          std::vector<double> params(N, 0.0), residuals(Camera::kNumPriorResiduals),
              jacobian(static_cast<std::size_t>(Camera::kNumPriorResiduals) * N);
          Camera::prior_residuals(params.data(), residuals.data(), jacobian.data());
          return jacobian;
        },
        "The Jacobian of the model's prior residuals (constant: the prior is linear), row-major, flattened.");
  }

  cls.def(
      "project_into",
      [](const Camera& c, Points3 X, Out2 uv, OutMask valid) {
        const size_t n = X.shape(0);
        require_rows("uv", uv.shape(0), n);
        require_rows("valid", valid.shape(0), n);
        nb::gil_scoped_release release;
        conica::project_batch(c, X.data(), n, uv.data(), valid.data());
      },
      nb::arg("X"), nb::arg("uv"), nb::arg("valid"));

  cls.def(
      "project_jacobians_into",
      [](const Camera& c, Points3 X, Out2 uv, OutMask valid, Out23 d_uv_d_X, Out2N d_uv_d_params) {
        const size_t n = X.shape(0);
        require_rows("uv", uv.shape(0), n);
        require_rows("valid", valid.shape(0), n);
        require_rows("d_uv_d_X", d_uv_d_X.shape(0), n);
        require_rows("d_uv_d_params", d_uv_d_params.shape(0), n);
        if (d_uv_d_params.shape(2) != static_cast<size_t>(N))
          throw nb::value_error("d_uv_d_params has the wrong width");
        const double* xp = X.data();
        double *up = uv.data(), *jx = d_uv_d_X.data(), *jp = d_uv_d_params.data();
        bool* vp = valid.data();
        nb::gil_scoped_release release;
        parallel_rows(n, [&](size_t begin, size_t end) {
          Mat23<double> dX;
          Mat2N<double, N> dP;
          for (size_t i = begin; i < end; ++i) {
            Vec2<double> q;
            vp[i] = c.project(Eigen::Map<const Vec3<double>>(xp + 3 * i), q, &dX, &dP);
            if (!vp[i]) {
              dX.setConstant(q[0]);  // NaN, as the pixel
              dP.setConstant(q[0]);
            }
            up[2 * i] = q[0];
            up[2 * i + 1] = q[1];
            Eigen::Map<Mat23<double>>(jx + 6 * i) = dX;
            Eigen::Map<Mat2N<double, N>>(jp + 2 * N * i) = dP;
          }
        });
      },
      nb::arg("X"), nb::arg("uv"), nb::arg("valid"), nb::arg("d_uv_d_X"), nb::arg("d_uv_d_params"));

  cls.def(
      "unproject_into",
      [](const Camera& c, Pixels uv, Out3 rays, OutMask valid) {
        const size_t n = uv.shape(0);
        require_rows("rays", rays.shape(0), n);
        require_rows("valid", valid.shape(0), n);
        nb::gil_scoped_release release;
        conica::unproject_batch(c, uv.data(), n, rays.data(), valid.data());
      },
      nb::arg("uv"), nb::arg("rays"), nb::arg("valid"));

  cls.def(
      "unproject_jacobians_into",
      [](const Camera& c, Pixels uv, Out3 rays, OutMask valid, Out32 d_ray_d_uv) {
        const size_t n = uv.shape(0);
        require_rows("rays", rays.shape(0), n);
        require_rows("valid", valid.shape(0), n);
        require_rows("d_ray_d_uv", d_ray_d_uv.shape(0), n);
        const double* up = uv.data();
        double *rp = rays.data(), *jp = d_ray_d_uv.data();
        bool* vp = valid.data();
        nb::gil_scoped_release release;
        parallel_rows(n, [&](size_t begin, size_t end) {
          Mat32<double> J;
          for (size_t i = begin; i < end; ++i) {
            Vec3<double> r;
            vp[i] = c.unproject(Eigen::Map<const Vec2<double>>(up + 2 * i), r, &J);
            if (!vp[i]) J.setConstant(r[0]);  // NaN, as the ray
            Eigen::Map<Vec3<double>>(rp + 3 * i) = r;
            Eigen::Map<Mat32<double>>(jp + 6 * i) = J;
          }
        });
      },
      nb::arg("uv"), nb::arg("rays"), nb::arg("valid"), nb::arg("d_ray_d_uv"));
}

}  // namespace

void bind_calibration(nanobind::module_& m);
void bind_geometry(nanobind::module_& m);

NB_MODULE(_core, m) {
  m.doc() = "conica's C++ core: camera models (see conica.models for the Python API)";

  nb::list registry;
  conica::Models::for_each([&](auto entry) {
    using Entry = decltype(entry);
    using Camera = typename Entry::template Model<double>;
    bind_model<Camera>(m, Entry::kId);
    registry.append(m.attr(Camera::kClassName));
  });
  m.attr("models") = registry;

  m.def(
      "set_batch_isa",
      [](const std::string& name) {
        try {
          conica::set_batch_isa(conica::batch_isa_from_string(name));
        } catch (const std::invalid_argument& e) {
          throw nb::value_error(e.what());
        }
      },
      nb::arg("isa"),
      "Makes every later batch project / unproject use the instruction set 'scalar', 'avx2', 'avx512' or 'neon' "
      "(process-wide; ValueError where this CPU lacks it). The default is the widest available, capped by the "
      "environment variable CONICA_SIMD.");
  m.def(
      "batch_isa", [] { return std::string(conica::to_string(conica::batch_isa())); },
      "The instruction set the batch calls use now.");
  m.def(
      "available_batch_isas",
      [] {
        std::vector<std::string> names;
        for (conica::BatchIsa isa : conica::available_batch_isas()) names.emplace_back(conica::to_string(isa));
        return names;
      },
      "The instruction sets this CPU and build have, narrowest first.");

  m.def(
      "eucm_conic_type", [](double alpha) { return std::string(conica::to_string(conica::eucm_conic_type(alpha))); },
      nb::arg("alpha"));
  m.def("eucm_max_ray_angle", &conica::eucm_max_ray_angle, nb::arg("alpha"), nb::arg("beta"));
  m.def("eucm_max_unproject_radius", &conica::eucm_max_unproject_radius, nb::arg("alpha"), nb::arg("beta"));
  m.def(
      "eucm_projection_curve",
      [](double alpha, double beta, ParamVector theta, Out2 rz) {
        require_rows("rz", rz.shape(0), theta.shape(0));
        for (size_t i = 0; i < theta.shape(0); ++i) {
          conica::eucm_projection_curve_point(alpha, beta, theta(i), rz(i, 0), rz(i, 1));
        }
      },
      nb::arg("alpha"), nb::arg("beta"), nb::arg("theta"), nb::arg("rz"));
  m.def(
      "eucm_from_ucm",
      [](const ParamVector& p) {
        const auto e = conica::eucm_from_ucm(to_params<conica::UCM<double>>(p));
        return std::vector<double>(e.data(), e.data() + e.size());
      },
      nb::arg("ucm_params"));
  bind_calibration(m);
  bind_geometry(m);
}
