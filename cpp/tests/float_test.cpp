// The models in single precision (issue 2): every model compiles with float
// and round-trips over the rays that land in the image, away from a fold.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "test_support.hpp"

namespace conica_test {
namespace {

using FloatModelTypes = conica::Models::Apply<::testing::Types, float>;

constexpr double kFloatEps = std::numeric_limits<float>::epsilon();
// A float pixel coordinate of ~1000 px has an ulp of 6e-5 px; a model is a
// few dozen flops, so allow 64 ulp of the largest coordinate, ~4e-3 px.
inline double float_pixel_tolerance(const Sample& s) { return 64 * kFloatEps * std::max(s.width, s.height); }
// At a fold the unprojection's discriminant vanishes quadratically in the
// distance to it, so float resolves rays only ~sqrt(eps) = 3e-4 rad from it;
// the float test stays 1e-2 rad inside (the double tests cover the rest).
constexpr double kFloatBoundaryMargin = 1e-2;

/// Whether the ray 1e-2 rad further from the axis along d's meridian is still
/// valid, i.e. (validity being one interval per meridian, validity_test.cpp)
/// d is at least that far inside the boundary.
template <typename Model>
bool well_inside(const Model& cam, const Vec3d& d) {
  const double theta = std::atan2(d.head<2>().norm(), d.z()), phi = std::atan2(d.y(), d.x());
  return theta + kFloatBoundaryMargin <= kPi && cam.valid(meridian_point(theta + kFloatBoundaryMargin, phi));
}

template <typename Model>
class FloatModels : public ::testing::Test {};
TYPED_TEST_SUITE(FloatModels, FloatModelTypes, ModelName);

TYPED_TEST(FloatModels, RoundTripOverTheImage) {
  using Model = TypeParam;
  using ModelD = WithScalar<Model, double>;
  for (const Sample& s : SamplesOf<Model>::get()) {
    const Model cam = make_model<Model>(s);
    const ModelD reference = make_model<ModelD>(s);
    int n_in_image = 0;
    Failures failures;
    for (const Vec3d& d : sphere_directions(5000)) {
      Vec2d uv_d;
      const bool in_image =
          reference.project(d, uv_d) && (uv_d.array() >= 0).all() && uv_d[0] < s.width && uv_d[1] < s.height;
      if (!in_image || !well_inside(reference, d)) continue;
      ++n_in_image;
      conica::Vec2<float> uv;
      conica::Vec3<float> ray;
      if (!cam.project(d.cast<float>(), uv) || !cam.unproject(uv, ray)) {
        failures.add("X=", str(d), " (uv=", str(uv_d), ") does not round-trip in float");
        continue;
      }
      const double pixel_error = (uv.cast<double>() - uv_d).norm();
      // A pixel error e moves the ray by e / pixels_per_radian (test_support.hpp).
      const double angle_error = angle_between(ray.cast<double>(), d);
      const double angle_allowed = float_pixel_tolerance(s) / pixels_per_radian(reference, d) + 64 * kFloatEps;
      if (!(pixel_error <= float_pixel_tolerance(s)) || !(angle_error <= angle_allowed)) {
        failures.add("X=", str(d), " float uv=", str(uv), " double uv=", str(uv_d), " ray error ", angle_error,
                     " rad > ", angle_allowed);
      }
    }
    EXPECT_EQ(failures.count, 0) << s.name << ": " << failures;
    EXPECT_GT(n_in_image, 100) << s.name;
  }
}

}  // namespace
}  // namespace conica_test
