// cpp/tests/model_samples.hpp — parameter sets every property test runs on:
// for each model a few realistic calibrations and the named edge cases of
// issue 2. Values quoted from a source say so; the focal lengths and principal
// points that a source does not give are chosen so that the model's field of
// view fills an image of the stated size (their exact values do not matter to
// any property, only their order of magnitude).
#pragma once

#include <string>
#include <vector>

#include "conica/conica.hpp"

namespace conica_test {

struct Sample {
  std::string name;
  std::vector<double> params;  // in the model's parameter order
  int width, height;
  bool sees_past_90;  // the valid region holds rays more than 90 deg off the optical axis
};

/// SamplesOf<Model>::get(): the samples of one model, for any scalar type.
template <typename Model>
struct SamplesOf;

template <typename S>
struct SamplesOf<conica::EUCM<S>> {
  // fu fv u0 v0 alpha beta
  static std::vector<Sample> get() {
    return {
        // Khomutenko et al. Table I (alpha, beta; 1296 x 966 images). FE185C057HA-1
        // is the paper's 185 deg lens; alpha > 0.5, so an ellipse that folds (eq. 39).
        {"table1_fe185c057ha1", {302.0, 301.5, 648.3, 482.1, 0.629, 1.02}, 1296, 966, true},
        {"table1_cf5m1414", {330.0, 330.4, 650.2, 479.8, 0.571, 1.18}, 1296, 966, true},
        {"table1_df6ha1b", {1120.0, 1119.0, 640.7, 485.3, 0.082, 5.50}, 1296, 966, true},
        {"table1_comp_m0814_mp", {2130.0, 2131.0, 647.5, 482.5, 0.007, 46.2}, 1296, 966, true},
        // Named edge cases: alpha = 0 is the pinhole (eta = z), 0.5 the parabola
        // (eq. 26), 1 the sphere rho with its fold at z = 0.
        {"alpha0", {400.0, 400.0, 320.0, 240.0, 0.0, 1.0}, 640, 480, false},
        {"alpha0.5", {250.0, 251.0, 320.5, 239.5, 0.5, 1.0}, 640, 480, true},
        {"alpha1", {300.0, 300.0, 319.5, 240.5, 1.0, 1.0}, 640, 480, false},
        {"beta0.01", {180.0, 180.0, 320.0, 240.0, 0.6, 0.01}, 640, 480, true},
        {"beta46", {900.0, 900.0, 320.0, 240.0, 0.3, 46.0}, 640, 480, true},
        // alpha 0.75, beta 0.5: the widest point of the ellipse is exactly
        // (r, z) = (2, -0.5) in binary floating point (see validity_test.cpp).
        {"alpha0.75_beta0.5", {200.0, 200.0, 320.0, 240.0, 0.75, 0.5}, 640, 480, true},
    };
  }
};

template <typename S>
struct SamplesOf<conica::UCM<S>> {
  // fu fv u0 v0 xi
  static std::vector<Sample> get() {
    return {
        {"xi0.9_fisheye", {565.0, 563.2, 640.4, 511.6, 0.9}, 1280, 1024, true},
        // xi > 1: the tangent from (0, 0, -xi) touches the sphere at z = -1/xi; beyond it the image folds.
        {"xi1.6_fold", {780.0, 781.0, 640.0, 512.0, 1.6}, 1280, 1024, true},
        {"xi0_pinhole", {500.0, 500.0, 320.0, 240.0, 0.0}, 640, 480, false},
        {"xi1_parabolic", {300.0, 300.0, 320.0, 240.0, 1.0}, 640, 480, true},
    };
  }
};

template <typename S>
struct SamplesOf<conica::UCMD<S>> {
  // fu fv u0 v0 xi k1 k2 k3 k4 k5 (k4, k5 tangential = OpenCV omnidir p1, p2)
  static std::vector<Sample> get() {
    return {
        // The camera of OpenCV's omnidir unit tests (modules/ccalib/test/test_omnidir.cpp,
        // 1280 x 960): D = (k1, k2, p1, p2) there, k3 = 0.
        {"opencv_omnidir_test",
         {384.8114878905080, 386.6814375399752, 631.9609941699916, 432.6685449908914, 0.936087907397598,
          -0.0014613319981768, -0.00329861110580401, 0.0, 0.00605760088590183, -0.00374209380722371},
         1280,
         960,
         true},
        // Like a cv2.omnidir calibration of a wider fisheye: xi > 1, so UCM's own fold.
        {"omnidir_like", {1050.0, 1048.0, 640.5, 480.5, 1.35, -0.25, 0.08, 0.0, 4e-4, -3e-4}, 1280, 960, true},
        // A distortion polynomial that folds (d(r D(r))/dr = 0 at r^2 ~ 11.7).
        {"radial_fold", {420.0, 421.0, 320.0, 240.0, 0.8, -0.1, 0.02, -0.001, 1e-3, -5e-4}, 640, 480, true},
        {"no_distortion", {400.0, 400.0, 320.0, 240.0, 0.95, 0.0, 0.0, 0.0, 0.0, 0.0}, 640, 480, true},
    };
  }
};

template <typename S>
struct SamplesOf<conica::DoubleSphere<S>> {
  // fu fv u0 v0 xi alpha
  static std::vector<Sample> get() {
    return {
        // Of the order of Basalt's double-sphere calibrations of the EuRoC
        // (752 x 480) and TUM-VI (512 x 512) cameras: xi slightly negative, alpha ~ 0.58.
        {"euroc_like", {349.7, 348.6, 365.1, 249.3, -0.21, 0.576}, 752, 480, true},
        {"tumvi_like", {158.3, 158.2, 254.9, 256.9, -0.18, 0.59}, 512, 512, true},
        {"alpha0.5", {300.0, 300.0, 320.0, 240.0, 0.3, 0.5}, 640, 480, true},
        {"alpha0.8", {250.0, 250.0, 320.0, 240.0, 0.4, 0.8}, 640, 480, true},
        {"alpha0.3", {420.0, 420.0, 320.0, 240.0, 0.7, 0.3}, 640, 480, true},
    };
  }
};

template <typename S>
struct SamplesOf<conica::KannalaBrandt4<S>> {
  // fu fv u0 v0 k1 k2 k3 k4
  static std::vector<Sample> get() {
    return {
        // The camera of OpenCV's fisheye unit tests (modules/calib3d/test/test_fisheye.cpp,
        // 1280 x 800). Its theta_d(theta) folds just past 93 deg.
        {"opencv_fisheye_test",
         {558.478087865323, 560.506767351568, 620.458515360843, 381.939424848348, -0.0014613319981768,
          -0.00329861110580401, 0.00605760088590183, -0.00374209380722371},
         1280,
         800,
         true},
        // Of the order of a TUM-VI equidistant calibration (512 x 512); folds near 173 deg.
        {"tumvi_like", {190.98, 190.97, 254.93, 256.90, 0.0035, 0.0007, 0.0021, -0.0002}, 512, 512, true},
        // The equidistant lens theta_d = theta: valid up to (not including) 180 deg.
        {"equidistant", {200.0, 200.0, 320.0, 240.0, 0.0, 0.0, 0.0, 0.0}, 640, 480, true},
    };
  }
};

template <typename S>
struct SamplesOf<conica::Pinhole<S>> {
  // fu fv u0 v0 k1 k2 p1 p2 k3 k4 k5 k6 (OpenCV order)
  static std::vector<Sample> get() {
    return {
        {"plain", {500.0, 500.0, 320.0, 240.0, 0, 0, 0, 0, 0, 0, 0, 0}, 640, 480, false},
        // Radial-tangential of the order of a EuRoC pinhole calibration.
        {"euroc_radtan", {458.65, 457.30, 367.2, 248.4, -0.283, 0.074, 1.8e-4, 1.8e-5, 0, 0, 0, 0}, 752, 480, false},
        // OpenCV's rational model with tangential terms.
        {"rational_tangential",
         {610.0, 609.0, 640.0, 360.0, -0.12, 0.03, 2.5e-4, -1.5e-4, -0.001, 0.18, -0.01, 0.002},
         1280,
         720,
         false},
        // Strong barrel distortion that folds at r^2 = 1 / (3 * 0.3) (46.5 deg).
        {"barrel_fold", {300.0, 300.0, 320.0, 240.0, -0.3, 0, 0, 0, 0, 0, 0, 0}, 640, 480, false},
    };
  }
};

}  // namespace conica_test
