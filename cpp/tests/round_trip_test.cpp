// Round trips over every model and sample (issue 2): project -> unproject
// gives back the unit direction over the whole sphere, unproject -> project
// gives back the pixel over and beyond the image, and the models that can see
// behind the camera do so.
#include <gtest/gtest.h>

#include "test_support.hpp"

namespace conica_test {
namespace {

constexpr int kDirections = 20000;
constexpr int kPixels = 20000;

/// Checks project -> unproject at direction d (which must project validly).
template <typename Model>
void check_direction_round_trip(const Model& cam, const Vec3d& d, const Vec2d& uv, Failures& failures) {
  Vec3d ray;
  if (!cam.unproject(uv, ray)) {
    failures.add("X=", str(d), " projects to uv=", str(uv), " which does not unproject");
    return;
  }
  const double error = angle_between(ray, d), tolerance = angle_tolerance(cam, d, uv);
  if (!(std::abs(ray.norm() - 1) <= kUnitNormTolerance) || !(error <= tolerance)) {
    failures.add("X=", str(d), " uv=", str(uv), " ray=", str(ray), " angle error ", error, " rad > ", tolerance);
  }
}

template <typename Model>
class RoundTrip : public ::testing::Test {};
TYPED_TEST_SUITE(RoundTrip, ModelTypes, ModelName);

TYPED_TEST(RoundTrip, ProjectThenUnprojectGivesTheDirection) {
  using Model = TypeParam;
  for (const Sample& s : SamplesOf<Model>::get()) {
    const Model cam = make_model<Model>(s);
    int n_valid = 0;
    Failures failures;
    for (const Vec3d& d : sphere_directions(kDirections)) {
      Vec2d uv;
      if (!cam.project(d, uv)) continue;
      ++n_valid;
      check_direction_round_trip(cam, d, uv, failures);
    }
    EXPECT_EQ(failures.count, 0) << s.name << ": " << failures;
    EXPECT_GT(n_valid, kDirections / 10) << s.name << ": too few directions project";
  }
}

TYPED_TEST(RoundTrip, UnprojectThenProjectGivesThePixel) {
  using Model = TypeParam;
  for (const Sample& s : SamplesOf<Model>::get()) {
    const Model cam = make_model<Model>(s);
    int n_valid = 0;
    Failures failures;
    for (const Vec2d& uv : pixels_over_and_beyond(s, kPixels)) {
      Vec3d ray;
      if (!cam.unproject(uv, ray)) {
        if (!all_nan(ray)) failures.add("uv=", str(uv), " is invalid but ray=", str(ray));
        continue;
      }
      ++n_valid;
      Vec2d back;
      if (!cam.project(ray, back)) {
        failures.add("uv=", str(uv), " unprojects to ray=", str(ray), " which does not project");
        continue;
      }
      const double error = (back - uv).norm(), tolerance = pixel_tolerance(cam, uv);
      if (!(std::abs(ray.norm() - 1) <= kUnitNormTolerance) || !(error <= tolerance)) {
        failures.add("uv=", str(uv), " ray=", str(ray), " back=", str(back), " error ", error, " px > ", tolerance);
      }
    }
    EXPECT_EQ(failures.count, 0) << s.name << ": " << failures;
    EXPECT_GT(n_valid, kPixels / 10) << s.name << ": too few pixels unproject";
  }
}

// The wide models (eucm, ucm, ds, kb4 and ucmd) must see rays more than 90 deg
// off the optical axis where their parameters allow it, and those rays must
// round-trip like any other; the samples that cannot (alpha 0, pinholes) must
// flag every ray behind the camera.
TYPED_TEST(RoundTrip, RaysPast90DegreesProjectExactlyWhereExpected) {
  using Model = TypeParam;
  for (const Sample& s : SamplesOf<Model>::get()) {
    const Model cam = make_model<Model>(s);
    int n_behind_valid = 0;
    Failures failures;
    for (const Vec3d& d : sphere_directions(kDirections)) {
      Vec2d uv;
      if (d.z() >= 0 || !cam.project(d, uv)) continue;
      ++n_behind_valid;
      check_direction_round_trip(cam, d, uv, failures);
    }
    EXPECT_EQ(failures.count, 0) << s.name << ": " << failures;
    if (s.sees_past_90) {
      EXPECT_GT(n_behind_valid, 0) << s.name << ": no ray past 90 deg projected";
    } else {
      EXPECT_EQ(n_behind_valid, 0) << s.name << ": a ray behind the camera projected";
    }
  }
}

}  // namespace
}  // namespace conica_test
