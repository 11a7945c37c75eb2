// The virtual cameras of conica/geometry/views.hpp: ray and project are
// inverse, and each keeps what it should (docs/geometry.md).
#include "conica/geometry/views.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace {

using conica::geometry::CylindricalView;
using conica::geometry::EquirectView;
using conica::geometry::PinholeView;
using conica::geometry::ViewIntrinsics;
using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kRoundTrip = 1e-9;                                      // px; atan2 / sin / cos of angles below 2 pi
const ViewIntrinsics kIntrinsics{150.0, 160.0, 319.5, 239.5, 640, 480};  // equirect: +-1.5 rad of latitude

template <typename View>
class ViewTest : public ::testing::Test {};
using Views = ::testing::Types<PinholeView, CylindricalView, EquirectView>;
TYPED_TEST_SUITE(ViewTest, Views);

TYPED_TEST(ViewTest, RayAndProjectAreInverse) {
  const TypeParam view{kIntrinsics};
  for (double u = 0; u < 640; u += 37.5) {
    for (double v = 0; v < 480; v += 29.5) {
      Vector3d ray;
      Vector2d uv;
      ASSERT_TRUE(view.ray(u, v, ray));
      ASSERT_TRUE(view.project(ray, uv));
      EXPECT_NEAR((uv - Vector2d(u, v)).norm(), 0.0, kRoundTrip) << u << ", " << v;
    }
  }
}

TEST(PinholeView, RejectsDirectionsBehind) {
  Vector2d uv;
  EXPECT_FALSE(PinholeView{kIntrinsics}.project(Vector3d(0.1, 0.0, -1.0), uv));
  EXPECT_TRUE(std::isnan(uv[0]));
}

TEST(CylindricalView, VerticalLineIsOneColumn) {
  const CylindricalView view{kIntrinsics};
  Vector2d first, uv;
  ASSERT_TRUE(view.project(Vector3d(1.5, -2.0, 0.7), first));
  for (double y = -2.0; y <= 2.0; y += 0.5) {
    ASSERT_TRUE(view.project(Vector3d(1.5, y, 0.7), uv));
    EXPECT_NEAR(uv[0], first[0], 1e-12);
  }
  EXPECT_NEAR(first[0], 319.5 + 150.0 * std::atan2(1.5, 0.7), 1e-12);  // azimuth times fx
}

TEST(EquirectView, SeesBehindAndHasNoRayBeyondThePoles) {
  const EquirectView view{kIntrinsics};
  Vector2d uv;
  ASSERT_TRUE(view.project(Vector3d(0.0, 0.0, -1.0), uv));
  EXPECT_NEAR(uv[0], 319.5 + 150.0 * 3.14159265358979323846, 1e-9);
  Vector3d ray;
  EXPECT_FALSE(view.ray(100.0, 239.5 + 160.0 * 1.6, ray));  // latitude 1.6 rad > pi / 2
}

TEST(WithView, UnknownNameThrows) {
  EXPECT_THROW(conica::geometry::with_view("fisheye", kIntrinsics, [](const auto&) {}), std::invalid_argument);
}

}  // namespace
