// conica/calib/camera_cache.hpp: a camera is built once per parameter values
// per thread, also when the corners of several cameras of one model
// interleave (a rig: Ceres evaluates the residual blocks in the order they
// were added, frame by frame, so camera 0, camera 1, camera 0, ...). Counted
// with a stand-in camera type that counts its constructions.
#include "conica/calib/camera_cache.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <limits>

namespace {

struct CountingCamera {
  static constexpr int kNumParams = 2;
  using Params = Eigen::Matrix<double, kNumParams, 1>;
  static inline int constructions = 0;
  explicit CountingCamera(const Params& p) : params(p) { ++constructions; }
  static bool params_valid(const Params& p) { return p[0] > 0; }
  Params params;
};

using conica::calib::cached_camera;

TEST(CameraCache, InterleavedCamerasAreBuiltOnceEach) {
  const double a[] = {300.0, 1.0}, b[] = {310.0, 2.0}, c[] = {320.0, 3.0}, d[] = {330.0, 4.0};
  CountingCamera::constructions = 0;
  for (int corner = 0; corner < 100; ++corner) {
    for (const double* p : {a, b, c, d}) {
      const CountingCamera* camera = cached_camera<CountingCamera>(p);
      ASSERT_NE(camera, nullptr);
      EXPECT_EQ(camera->params[0], p[0]);
      EXPECT_EQ(camera->params[1], p[1]);
    }
  }
  EXPECT_EQ(CountingCamera::constructions, 4);
}

TEST(CameraCache, NewValuesAtTheSameAddressRebuildTheCamera) {
  double p[] = {400.0, 1.0};  // values no other test uses: the cache outlives a test
  CountingCamera::constructions = 0;
  EXPECT_EQ(cached_camera<CountingCamera>(p)->params[1], 1.0);
  p[1] = 1.5;  // Ceres moves the parameter block in place
  EXPECT_EQ(cached_camera<CountingCamera>(p)->params[1], 1.5);
  EXPECT_EQ(CountingCamera::constructions, 2);
}

TEST(CameraCache, ValuesOutsideTheDomainGiveNoCameraAndNaNIsNeverCached) {
  const double bad[] = {-1.0, 0.0}, nan[] = {std::numeric_limits<double>::quiet_NaN(), 0.0};
  CountingCamera::constructions = 0;
  EXPECT_EQ(cached_camera<CountingCamera>(bad), nullptr);
  EXPECT_EQ(cached_camera<CountingCamera>(nan), nullptr);
  EXPECT_EQ(cached_camera<CountingCamera>(nan), nullptr);
  EXPECT_EQ(CountingCamera::constructions, 0);
}

}  // namespace
