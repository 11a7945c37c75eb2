// conica/geometry/views.hpp — virtual cameras to rectify into (docs/geometry.md).
//
// Each view maps an output pixel (u, v) to a ray in its own frame (`ray`) and
// back (`project`), with the frame of docs/conventions.md (z forward, x right,
// y down) and its own intrinsics fx, fy, cx, cy:
//
//   pinhole:          a = (u - cx) / fx, b = (v - cy) / fy, ray = (a, b, 1);
//                     straight lines stay straight; field of view < 180 deg.
//   cylindrical:      phi = (u - cx) / fx (azimuth about y), h = (v - cy) / fy,
//                     ray = (sin phi, h, cos phi); vertical lines and the
//                     horizon stay straight; any horizontal field of view.
//   equirectangular:  lon = (u - cx) / fx, lat = (v - cy) / fy (lat > 0 below
//                     the horizon, as y points down),
//                     ray = (cos lat sin lon, sin lat, cos lat cos lon); keeps
//                     every direction, so a field of view beyond 180 deg.
//
// Rays are not normalised (pinhole, cylindrical): every model is invariant to
// scaling a point by a positive factor. `project` takes any nonzero direction.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <stdexcept>
#include <string>

#include "conica/types.hpp"

namespace conica::geometry {

inline constexpr double kHalfPi = 1.57079632679489661923;

/// Intrinsics of a virtual camera: fx, fy in pixels per unit of the view's
/// coordinate (per radian for the angular axes), (cx, cy) the pixel of the
/// view's axis, and the output size.
struct ViewIntrinsics {
  double fx, fy, cx, cy;
  int width, height;
};

struct PinholeView {
  static constexpr const char* kName = "pinhole";
  ViewIntrinsics k;

  bool ray(double u, double v, Vec3<double>& r) const {
    r << (u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0;
    return true;
  }

  /// Valid for directions in front of the image plane (z > 0).
  bool project(const Vec3<double>& r, Vec2<double>& uv) const {
    if (!(r[2] > 0.0)) {
      uv.setConstant(detail::quiet_nan<double>());
      return false;
    }
    uv << k.fx * r[0] / r[2] + k.cx, k.fy * r[1] / r[2] + k.cy;
    return true;
  }
};

struct CylindricalView {
  static constexpr const char* kName = "cylindrical";
  ViewIntrinsics k;

  bool ray(double u, double v, Vec3<double>& r) const {
    const double phi = (u - k.cx) / k.fx;
    r << std::sin(phi), (v - k.cy) / k.fy, std::cos(phi);
    return true;
  }

  /// Valid off the cylinder's axis (the y axis); phi in (-pi, pi].
  bool project(const Vec3<double>& r, Vec2<double>& uv) const {
    const double rho = std::hypot(r[0], r[2]);
    if (!(rho > 0.0)) {
      uv.setConstant(detail::quiet_nan<double>());
      return false;
    }
    uv << k.fx * std::atan2(r[0], r[2]) + k.cx, k.fy * r[1] / rho + k.cy;
    return true;
  }
};

struct EquirectView {
  static constexpr const char* kName = "equirect";
  ViewIntrinsics k;

  /// Invalid beyond the poles (|lat| > pi / 2).
  bool ray(double u, double v, Vec3<double>& r) const {
    const double lon = (u - k.cx) / k.fx, lat = (v - k.cy) / k.fy;
    if (!(std::abs(lat) <= kHalfPi)) {
      r.setConstant(detail::quiet_nan<double>());
      return false;
    }
    const double c = std::cos(lat);
    r << c * std::sin(lon), std::sin(lat), c * std::cos(lon);
    return true;
  }

  /// Valid for every nonzero direction; lon in (-pi, pi], lat in [-pi/2, pi/2].
  bool project(const Vec3<double>& r, Vec2<double>& uv) const {
    const double rho = std::hypot(r[0], r[2]);
    if (!(rho > 0.0 || r[1] != 0.0)) {
      uv.setConstant(detail::quiet_nan<double>());
      return false;
    }
    uv << k.fx * std::atan2(r[0], r[2]) + k.cx, k.fy * std::atan2(r[1], rho) + k.cy;
    return true;
  }
};

/// Calls f(view) with the view of the given name ("pinhole", "cylindrical",
/// "equirect"); throws std::invalid_argument for another name.
template <typename F>
decltype(auto) with_view(const std::string& name, const ViewIntrinsics& k, F&& f) {
  if (name == PinholeView::kName) return f(PinholeView{k});
  if (name == CylindricalView::kName) return f(CylindricalView{k});
  if (name == EquirectView::kName) return f(EquirectView{k});
  throw std::invalid_argument("unknown view '" + name + "' (known: pinhole, cylindrical, equirect)");
}

}  // namespace conica::geometry
