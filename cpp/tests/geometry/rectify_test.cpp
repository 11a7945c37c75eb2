// conica/geometry/rectify.hpp over every registered model: the maps are the
// per-point composition view ray -> rotation -> project, masked where that
// has no valid pixel inside the source image, and the same on any number of
// threads.
#include "conica/geometry/rectify.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "conica/conica.hpp"

namespace {

using conica::geometry::EquirectView;
using conica::geometry::ImageSize;
using conica::geometry::kMaskedValue;
using conica::geometry::Mat33;
using conica::geometry::PinholeView;
using conica::geometry::rectify_maps;
using conica::geometry::rotation_source_from_virtual;
using conica::geometry::ViewIntrinsics;

constexpr double kFloatRounding = 1e-3;  // px: float32 maps of coordinates below ~1300

// One plausible camera per model, on a 1296 x 966 image.
template <typename Camera>
Camera make();
template <>
conica::EUCM<double> make() {
  return conica::EUCM<double>((conica::EUCM<double>::Params() << 330, 330, 648, 483, 0.63, 1.02).finished());
}
template <>
conica::UCM<double> make() {
  return conica::UCM<double>((conica::UCM<double>::Params() << 520, 520, 648, 483, 0.9).finished());
}
template <>
conica::UCMD<double> make() {
  return conica::UCMD<double>(
      (conica::UCMD<double>::Params() << 700, 700, 648, 483, 1.2, -0.2, 0.05, 0, 5e-4, -3e-4).finished());
}
template <>
conica::DoubleSphere<double> make() {
  return conica::DoubleSphere<double>(
      (conica::DoubleSphere<double>::Params() << 300, 300, 648, 483, -0.2, 0.6).finished());
}
template <>
conica::KannalaBrandt4<double> make() {
  return conica::KannalaBrandt4<double>(
      (conica::KannalaBrandt4<double>::Params() << 380, 380, 648, 483, -0.0015, -0.0033, 0.006, -0.0037).finished());
}
template <>
conica::Pinhole<double> make() {
  return conica::Pinhole<double>(
      (conica::Pinhole<double>::Params() << 900, 900, 648, 483, -0.3, 0.1, 1e-3, -1e-3, 0, 0, 0, 0).finished());
}

constexpr ImageSize kSource{1296, 966};

template <typename Camera>
class RectifyTest : public ::testing::Test {};
using Cameras = conica::Models::Apply<::testing::Types, double>;
TYPED_TEST_SUITE(RectifyTest, Cameras);

// Expects the maps of `view` to be the composition written out here, pixel by
// pixel, with the ray given by `ray_of(u, v)` (the view's formula, by hand).
// Returns the number of masked pixels.
template <typename Camera, typename View, typename RayOf>
int expect_composition(const Camera& camera, const View& view, const Mat33& R, RayOf ray_of) {
  const int w = view.k.width, h = view.k.height;
  std::vector<float> mx(w * h), my(w * h);
  std::vector<std::uint8_t> mask(w * h);
  rectify_maps(camera, kSource, view, R, mx.data(), my.data(), mask.data());
  int valid = 0, masked = 0;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      Eigen::Vector2d uv;
      const bool ok = camera.project(R * ray_of(u, v), uv) && uv[0] >= 0 && uv[0] <= kSource.width - 1 && uv[1] >= 0 &&
                      uv[1] <= kSource.height - 1;
      const int i = v * w + u;
      EXPECT_EQ(mask[i] != 0, ok) << u << ", " << v;
      if (ok) {
        ++valid;
        EXPECT_NEAR(mx[i], uv[0], kFloatRounding);
        EXPECT_NEAR(my[i], uv[1], kFloatRounding);
      } else {
        ++masked;
        EXPECT_EQ(mx[i], kMaskedValue);
        EXPECT_EQ(my[i], kMaskedValue);
      }
    }
  }
  EXPECT_GT(valid, 0);
  return masked;
}

TYPED_TEST(RectifyTest, PinholeMapsAreThePerPointComposition) {
  // 160 x 120 px at fx 20: 152 x 143 deg, past the edges of the pinhole's image.
  const PinholeView view{ViewIntrinsics{20.0, 20.0, 79.5, 59.5, 160, 120}};
  expect_composition(make<TypeParam>(), view, rotation_source_from_virtual(0.3, -0.1, 0.05),
                     [](int u, int v) { return Eigen::Vector3d((u - 79.5) / 20.0, (v - 59.5) / 20.0, 1.0); });
}

TYPED_TEST(RectifyTest, EquirectMapsAreThePerPointComposition) {
  // 200 px at 40 px/rad: 286 deg of longitude, past every model's field of view.
  const EquirectView view{ViewIntrinsics{40.0, 40.0, 99.5, 49.5, 200, 100}};
  const int masked =
      expect_composition(make<TypeParam>(), view, rotation_source_from_virtual(-0.2, 0.1, 0.0), [](int u, int v) {
        const double lon = (u - 99.5) / 40.0, lat = (v - 49.5) / 40.0;
        return Eigen::Vector3d(std::cos(lat) * std::sin(lon), std::sin(lat), std::cos(lat) * std::cos(lon));
      });
  EXPECT_GT(masked, 0);
}

TYPED_TEST(RectifyTest, ThreadsGiveTheSameMaps) {
  const TypeParam camera = make<TypeParam>();
  const EquirectView view{ViewIntrinsics{60.0, 60.0, 100.0, 50.0, 201, 101}};
  const Mat33 R = rotation_source_from_virtual(-0.2, 0.1, 0.0);
  std::vector<float> x1(201 * 101), y1(201 * 101), x3(201 * 101), y3(201 * 101);
  std::vector<std::uint8_t> m1(201 * 101), m3(201 * 101);
  rectify_maps(camera, kSource, view, R, x1.data(), y1.data(), m1.data(), 1);
  rectify_maps(camera, kSource, view, R, x3.data(), y3.data(), m3.data(), 3);
  EXPECT_EQ(x1, x3);
  EXPECT_EQ(y1, y3);
  EXPECT_EQ(m1, m3);
}

TEST(Rectify, DirectionsBeyondTheModelAreMasked) {
  // The 185-deg EUCM lens sees up to ~126 deg (eq. 39); this view looks straight back.
  const auto camera = make<conica::EUCM<double>>();
  const PinholeView view{ViewIntrinsics{32.0, 32.0, 31.5, 23.5, 64, 48}};
  std::vector<float> mx(64 * 48), my(64 * 48);
  std::vector<std::uint8_t> mask(64 * 48, 1);
  rectify_maps(camera, kSource, view, rotation_source_from_virtual(3.14159265358979323846, 0, 0), mx.data(), my.data(),
               mask.data());
  for (int i = 0; i < 64 * 48; ++i) {
    EXPECT_EQ(mask[i], 0);
    EXPECT_EQ(mx[i], kMaskedValue);
  }
}

TEST(Rectify, NullMaskIsAllowed) {
  const auto camera = make<conica::EUCM<double>>();
  const PinholeView view{ViewIntrinsics{32.0, 32.0, 31.5, 23.5, 64, 48}};
  std::vector<float> mx(64 * 48), my(64 * 48);
  rectify_maps(camera, kSource, view, Mat33::Identity(), mx.data(), my.data(), nullptr);
  // Pixel (31, 23): ray (x, y, 1) with x = y = -0.5 / 32; eq. 11 by hand: u = u0 + fu x / eta.
  const double x = -0.5 / 32.0, eta = 0.63 * std::sqrt(1.02 * 2 * x * x + 1.0) + 0.37;
  EXPECT_NEAR(mx[23 * 64 + 31], 648.0 + 330.0 * x / eta, kFloatRounding);
}

TEST(Rectify, EmptySizesThrow) {
  const auto camera = make<conica::EUCM<double>>();
  const PinholeView view{ViewIntrinsics{32.0, 32.0, 31.5, 23.5, 64, 48}};
  float x, y;
  EXPECT_THROW(rectify_maps(camera, ImageSize{0, 10}, view, Mat33::Identity(), &x, &y, nullptr), std::invalid_argument);
}

}  // namespace
