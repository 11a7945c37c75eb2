// Golden values, one point per model, derived by hand from the models'
// formulas (not from conica): each comment shows the derivation, evaluated
// step by step with Python 3's math module in double precision, e.g.
//   python3 -c "from math import sqrt; rho = sqrt(1.02*(0.8**2+0.35**2)+0.1**2); ..."
// Values are quoted with 17 significant digits (repr of the Python float).
// Where another library implements the model, it was run on the same input
// as a second, independent source (numbers quoted below each derivation).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "test_support.hpp"

namespace conica_test {
namespace {

// The hand derivation is exact up to its own rounding, ~1e-13 px at these magnitudes.
constexpr double kGoldenTolerance = 1e-9;  // px (issue 2)

template <typename Model>
void expect_golden(const std::vector<double>& params, const Vec3d& X, const Vec2d& expected) {
  typename Model::Params p;
  for (int i = 0; i < Model::kNumParams; ++i) p[i] = params[i];
  const Model cam(p);
  Vec2d uv;
  ASSERT_TRUE(cam.project(X, uv)) << Model::kName;
  EXPECT_NEAR(uv[0], expected[0], kGoldenTolerance) << Model::kName;
  EXPECT_NEAR(uv[1], expected[1], kGoldenTolerance) << Model::kName;
  // And back: the golden pixel unprojects to the direction of X.
  Vec3d ray;
  ASSERT_TRUE(cam.unproject(expected, ray)) << Model::kName;
  EXPECT_LE(angle_between(ray, X.normalized()), angle_tolerance(cam, X.normalized(), expected)) << Model::kName;
}

// Table I's FE185C057HA-1 shape (alpha 0.629, beta 1.02), a ray 96.5 deg off the axis.
// Eq. 11:
//   rho = sqrt(1.02 (0.8^2 + 0.35^2) + 0.1^2) = sqrt(0.78775) = 0.8875528153298823
//   eta = 0.629 rho + 0.371 (-0.1)            = 0.5211707208424959
//   u = 302 * 0.8 / eta + 648.3               = 1111.8717056580667
//   v = 301.5 * (-0.35) / eta + 482.1         = 279.6231612600684
// (pycolmap 4.2's EUCM returns NaN for z < 0, so it cannot confirm this one;
// see EucmInFront.)
TEST(Golden, EucmBehindTheCamera) {
  expect_golden<conica::EUCM<double>>({302.0, 301.5, 648.3, 482.1, 0.629, 1.02}, Vec3d(0.8, -0.35, -0.1),
                                      Vec2d(1111.8717056580667, 279.6231612600684));
}

// The same camera, a point in front:
//   rho = sqrt(1.02 (0.8^2 + 0.35^2) + 0.6^2) = 1.0666536457538596
//   eta = 0.629 rho + 0.371 * 0.6               = 0.8935251431791776
//   u = 302 * 0.8 / eta + 648.3 = 918.689705140678;  v = 301.5 (-0.35) / eta + 482.1 = 364.00035747115044
// pycolmap 4.2, Camera(model="EUCM", ...).img_from_cam: (918.689705140678, 364.0003574711505).
TEST(Golden, EucmInFront) {
  expect_golden<conica::EUCM<double>>({302.0, 301.5, 648.3, 482.1, 0.629, 1.02}, Vec3d(0.8, -0.35, 0.6),
                                      Vec2d(918.689705140678, 364.00035747115044));
}

// UCM xi = 1.6 (fold at z / rho = -1 / xi = -0.625; this point has -0.424).
// Eq. 6:
//   rho = sqrt(0.5^2 + 0.4^2 + 0.3^2) = 0.7071067811865476
//   den = -0.3 + 1.6 rho              = 0.8313708498984762
//   u = 780 * 0.5 / den + 640         = 1109.1047323196685
//   v = 781 * 0.4 / den + 512         = 887.7649189145243
// OpenCV 5.1 cv2.omnidir.projectPoints (xi 1.6, D = 0): (1109.1047323196685, 887.7649189145243).
TEST(Golden, UcmPastTheFoldOfTheUnitSphere) {
  expect_golden<conica::UCM<double>>({780.0, 781.0, 640.0, 512.0, 1.6}, Vec3d(0.5, 0.4, -0.3),
                                     Vec2d(1109.1047323196685, 887.7649189145243));
}

// UCM-D, eq. 6 then eq. 7 (delta_x = 2 k4 x y + k5 (r^2 + 2 x^2),
// delta_y = 2 k5 x y + k4 (r^2 + 2 y^2)) then eq. 8:
//   rho = sqrt(0.3^2 + 0.2^2 + 0.6^2) = 0.7;  den = 0.6 + 1.35 * 0.7 = 1.545
//   m = (0.3, -0.2) / den = (0.1941747572815534, -0.12944983818770228)
//   r^2 = 0.054461096972172475;  D = 1 - 0.25 r^2 + 0.08 r^4 = 0.9866220066436299
//   xd = mx D + 2 (4e-4) mx my + (-3e-4)(r^2 + 2 mx^2) = 0.19151801932502696
//   yd = my D + 2 (-3e-4) mx my + (4e-4)(r^2 + 2 my^2) = -0.12766778733062356
//   u = 1050 xd + 640.5 = 841.5939202912783;  v = 1048 yd + 480.5 = 346.70415887750653
// OpenCV 5.1 cv2.omnidir.projectPoints (D = k1 k2 p1 p2): (841.5939202912782, 346.70415887750653).
TEST(Golden, UcmdWithTangentialTerms) {
  expect_golden<conica::UCMD<double>>({1050.0, 1048.0, 640.5, 480.5, 1.35, -0.25, 0.08, 0.0, 4e-4, -3e-4},
                                      Vec3d(0.3, -0.2, 0.6), Vec2d(841.5939202912783, 346.70415887750653));
}

// Double Sphere projection (Usenko et al. 2018), a ray 101 deg off the axis:
//   d1 = sqrt(0.9^2 + 0.5^2 + 0.2^2) = 1.0488088481701516
//   zeta = -0.18 d1 - 0.2 = -0.3887855926706273
//   d2 = sqrt(0.9^2 + 0.5^2 + zeta^2) = 1.1005245281538485
//   den = 0.59 d2 + 0.41 zeta = 0.48990737861581335
//   u = 158.3 (-0.9) / den + 254.9 = -35.91007190080589
//   v = 158.2 (0.5) / den + 256.9 = 418.3590909479451
// (valid: z = -0.2 > -w2 d1 with w1 = 0.41 / 0.59, w2 = (w1 + xi) / sqrt(2 w1 xi + xi^2 + 1)).
TEST(Golden, DoubleSphereBehindTheCamera) {
  expect_golden<conica::DoubleSphere<double>>({158.3, 158.2, 254.9, 256.9, -0.18, 0.59}, Vec3d(-0.9, 0.5, -0.2),
                                              Vec2d(-35.91007190080589, 418.3590909479451));
}

// Kannala-Brandt with OpenCV's fisheye test camera rounded to five digits:
//   r = hypot(0.6, -0.45) = 0.75;  theta = atan2(0.75, 0.2) = 1.3101939350475555
//   theta_d = theta (1 + k1 t^2 + k2 t^4 + k3 t^6 + k4 t^8) = 1.2917456350168297
//   u = 558.48 theta_d 0.6 / r + 620.46 = 1197.5912817953592
//   v = 560.51 theta_d (-0.45) / r + 381.94 = -52.481807529969956
// OpenCV 5.1 cv2.fisheye.projectPoints: (1197.5912817953595, -52.48180752997001).
TEST(Golden, KannalaBrandtWithOpenCvsTestCoefficients) {
  expect_golden<conica::KannalaBrandt4<double>>(
      {558.48, 560.51, 620.46, 381.94, -0.0014613, -0.0032986, 0.0060576, -0.0037421}, Vec3d(0.6, -0.45, 0.2),
      Vec2d(1197.5912817953592, -52.481807529969956));
}

// Near the axis KB4 switches to Taylor series (below r / z = 1e-2). The
// closed form theta = atan2(r, z), m = theta_d (x, y) / r has no cancellation
// for small r, so it is a reference good to a few ulp on both sides of the
// switch; the series must match it to that, not just to 1e-9 px.
TEST(Golden, KannalaBrandtSeriesMatchesTheClosedFormNearTheAxis) {
  constexpr double kRelative = 1e-13;  // of the distance from the principal point
  const std::vector<double> p = {558.48, 560.51, 620.46, 381.94, -0.0014613, -0.0032986, 0.0060576, -0.0037421};
  conica::KannalaBrandt4<double>::Params params;
  for (int i = 0; i < 8; ++i) params[i] = p[i];
  const conica::KannalaBrandt4<double> cam(params);
  for (double t : {1e-4, 1e-3, 5e-3, 1e-2 * (1 - 1e-9), 1e-2 * (1 + 1e-9), 2e-2}) {
    const Vec3d X(0.6 * t, -0.8 * t, 1.0);  // r / z = t
    const double r = std::hypot(X.x(), X.y()), theta = std::atan2(r, X.z()), t2 = theta * theta;
    const double theta_d = theta * (1 + t2 * (p[4] + t2 * (p[5] + t2 * (p[6] + t2 * p[7]))));
    const Vec2d expected(p[0] * theta_d * X.x() / r + p[2], p[1] * theta_d * X.y() / r + p[3]);
    Vec2d uv;
    ASSERT_TRUE(cam.project(X, uv));
    EXPECT_LE((uv - expected).norm(), kRelative * (expected - Vec2d(p[2], p[3])).norm())
        << "r/z=" << t << " uv=" << str(uv) << " expected=" << str(expected);
  }
}

// Pinhole with OpenCV's rational + tangential distortion (eq. 3-5):
//   x' = 0.4 / 1.1 = 0.36363636363636365;  y' = 0.25 / 1.1 = 0.22727272727272727
//   r^2 = 0.18388429752066116
//   D = (1 - 0.12 r^2 + 0.03 r^4 - 0.001 r^6) / (1 + 0.18 r^2 - 0.01 r^4 + 0.002 r^6) = 0.9478768515479814
//   x'' = x' D + 2 p1 x' y' + p2 (r^2 + 2 x'^2) = 0.34465656171992715   (p1 = 2.5e-4, p2 = -1.5e-4)
//   y'' = y' D + p1 (r^2 + 2 y'^2) + 2 p2 x' y' = 0.21547356130222717
//   u = 610 x'' + 640 = 850.2405026491556;  v = 609 y'' + 360 = 491.2233988330563
// OpenCV 5.1 cv2.projectPoints (rational model): (850.2405026491556, 491.22339883305636).
TEST(Golden, PinholeRationalTangential) {
  expect_golden<conica::Pinhole<double>>(
      {610.0, 609.0, 640.0, 360.0, -0.12, 0.03, 2.5e-4, -1.5e-4, -0.001, 0.18, -0.01, 0.002}, Vec3d(0.4, 0.25, 1.1),
      Vec2d(850.2405026491556, 491.2233988330563));
}

}  // namespace
}  // namespace conica_test
