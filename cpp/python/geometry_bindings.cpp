// conica._core geometry functions: rectification maps from any registered
// camera to a virtual view, and the views' own batch ray / project. The
// Python API over them is conica.rectify.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>

#include <cstdint>
#include <string>

#include "batch_arrays.hpp"
#include "conica/conica.hpp"
#include "conica/geometry/rectify.hpp"

namespace nb = nanobind;
using conica::Vec2;
using conica::Vec3;
using conica::geometry::ImageSize;
using conica::geometry::Mat33;
using conica::geometry::ViewIntrinsics;
using conica_python::Out2;
using conica_python::Out3;
using conica_python::OutMask;
using conica_python::Pixels;
using conica_python::Points3;
using conica_python::require_rows;

namespace {

using Map = nb::ndarray<float, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using Mask = nb::ndarray<std::uint8_t, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using Rotation = nb::ndarray<const double, nb::shape<3, 3>, nb::c_contig, nb::device::cpu>;
using RotationOut = nb::ndarray<double, nb::shape<3, 3>, nb::c_contig, nb::device::cpu>;

ViewIntrinsics intrinsics(double fx, double fy, double cx, double cy, int width, int height) {
  if (!(fx > 0.0 && fy > 0.0)) throw nb::value_error("view: fx and fy must be > 0");
  if (width <= 0 || height <= 0) throw nb::value_error("view: width and height must be > 0");
  return {fx, fy, cx, cy, width, height};
}

void require_shape(const char* what, size_t rows, size_t cols, size_t want_rows, size_t want_cols) {
  if (rows != want_rows || cols != want_cols) {
    throw nb::value_error((std::string(what) + " has shape (" + std::to_string(rows) + ", " + std::to_string(cols) +
                           "), expected (" + std::to_string(want_rows) + ", " + std::to_string(want_cols) + ")")
                              .c_str());
  }
}

template <typename Camera>
void bind_rectify_maps(nb::module_& m) {
  m.def(
      "rectify_maps",
      [](const Camera& camera, int source_width, int source_height, const std::string& view_name, double fx, double fy,
         double cx, double cy, int width, int height, Rotation R_source_from_virtual, Map map_x, Map map_y, Mask mask,
         int num_threads) {
        const ViewIntrinsics k = intrinsics(fx, fy, cx, cy, width, height);
        if (source_width <= 0 || source_height <= 0) throw nb::value_error("source size must be > 0");
        const size_t h = static_cast<size_t>(height), w = static_cast<size_t>(width);
        require_shape("map_x", map_x.shape(0), map_x.shape(1), h, w);
        require_shape("map_y", map_y.shape(0), map_y.shape(1), h, w);
        require_shape("mask", mask.shape(0), mask.shape(1), h, w);
        const Mat33 R = Eigen::Map<const Mat33>(R_source_from_virtual.data());
        float *mx = map_x.data(), *my = map_y.data();
        std::uint8_t* mk = mask.data();
        conica::geometry::with_view(view_name, k, [&](const auto& view) {
          nb::gil_scoped_release release;
          conica::geometry::rectify_maps(camera, ImageSize{source_width, source_height}, view, R, mx, my, mk,
                                         num_threads);
        });
      },
      nb::arg("camera"), nb::arg("source_width"), nb::arg("source_height"), nb::arg("view"), nb::arg("fx"),
      nb::arg("fy"), nb::arg("cx"), nb::arg("cy"), nb::arg("width"), nb::arg("height"),
      nb::arg("R_source_from_virtual"), nb::arg("map_x"), nb::arg("map_y"), nb::arg("mask"), nb::arg("num_threads"));
}

}  // namespace

void bind_geometry(nb::module_& m) {
  conica::Models::for_each([&](auto entry) { bind_rectify_maps<typename decltype(entry)::template Model<double>>(m); });

  m.def(
      "rotation_source_from_virtual",
      [](double yaw, double pitch, double roll, RotationOut R) {
        Eigen::Map<Mat33>(R.data()) = conica::geometry::rotation_source_from_virtual(yaw, pitch, roll);
      },
      nb::arg("yaw"), nb::arg("pitch"), nb::arg("roll"), nb::arg("R"));

  m.def(
      "view_rays",
      [](const std::string& view_name, double fx, double fy, double cx, double cy, int width, int height, Pixels uv,
         Out3 rays, OutMask valid) {
        const size_t n = uv.shape(0);
        require_rows("rays", rays.shape(0), n);
        require_rows("valid", valid.shape(0), n);
        const double* up = uv.data();
        double* rp = rays.data();
        bool* vp = valid.data();
        conica::geometry::with_view(view_name, intrinsics(fx, fy, cx, cy, width, height), [&](const auto& view) {
          for (size_t i = 0; i < n; ++i) {
            Vec3<double> r;
            vp[i] = view.ray(up[2 * i], up[2 * i + 1], r);
            Eigen::Map<Vec3<double>>(rp + 3 * i) = r;
          }
        });
      },
      nb::arg("view"), nb::arg("fx"), nb::arg("fy"), nb::arg("cx"), nb::arg("cy"), nb::arg("width"), nb::arg("height"),
      nb::arg("uv"), nb::arg("rays"), nb::arg("valid"));

  m.def(
      "view_project",
      [](const std::string& view_name, double fx, double fy, double cx, double cy, int width, int height, Points3 rays,
         Out2 uv, OutMask valid) {
        const size_t n = rays.shape(0);
        require_rows("uv", uv.shape(0), n);
        require_rows("valid", valid.shape(0), n);
        const double* rp = rays.data();
        double* up = uv.data();
        bool* vp = valid.data();
        conica::geometry::with_view(view_name, intrinsics(fx, fy, cx, cy, width, height), [&](const auto& view) {
          for (size_t i = 0; i < n; ++i) {
            Vec2<double> q;
            vp[i] = view.project(Eigen::Map<const Vec3<double>>(rp + 3 * i), q);
            Eigen::Map<Vec2<double>>(up + 2 * i) = q;
          }
        });
      },
      nb::arg("view"), nb::arg("fx"), nb::arg("fy"), nb::arg("cx"), nb::arg("cy"), nb::arg("width"), nb::arg("height"),
      nb::arg("rays"), nb::arg("uv"), nb::arg("valid"));
}
