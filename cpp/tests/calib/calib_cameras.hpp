// cpp/tests/calib/calib_cameras.hpp — one camera per registered model to
// calibrate in the solver tests: its true parameters, its image size, the
// parameters a calibration of it holds fixed, and how far from the truth the
// solver's start is.
#pragma once

#include <string>
#include <vector>

#include "conica/conica.hpp"

namespace conica_calib_test {

struct CalibCamera {
  std::vector<double> truth;
  int width = 0, height = 0;
  std::vector<std::string> fixed;  ///< held at the truth
  std::vector<double> start;       ///< the perturbed start of the solve
};

template <typename Camera>
struct CameraFor;

// The paper's FE185C057HA-1 (Table I: alpha 0.629, beta 1.02) at 1296 x 966.
template <typename S>
struct CameraFor<conica::EUCM<S>> {
  static CalibCamera get() {
    return {{350, 350, 648, 483, 0.63, 1.02}, 1296, 966, {}, {330, 365, 640, 490, 0.58, 1.1}};
  }
};

// The same lens as UCM: xi = alpha / (1 - alpha), fu_ucm = fu_eucm / (1 - alpha).
template <typename S>
struct CameraFor<conica::UCM<S>> {
  static CalibCamera get() { return {{946, 946, 648, 483, 1.7}, 1296, 966, {}, {900, 980, 640, 490, 1.5}}; }
};

// A Mei-style omnidirectional calibration: radial k1, k2 and both tangential
// terms free; k3 fixed at zero, as OpenCV's omnidir does by default.
template <typename S>
struct CameraFor<conica::UCMD<S>> {
  static CalibCamera get() {
    return {{720, 722, 650, 480, 0.95, -0.12, 0.03, 0.0, 4e-4, -3e-4},
            1296,
            966,
            {"k3"},
            {700, 700, 640, 490, 0.9, 0.0, 0.0, 0.0, 0.0, 0.0}};
  }
};

// Like Basalt's TUM-VI double-sphere calibration, scaled to 1296 x 966.
template <typename S>
struct CameraFor<conica::DoubleSphere<S>> {
  static CalibCamera get() {
    return {{400, 401, 650, 480, -0.18, 0.59}, 1296, 966, {}, {380, 420, 640, 490, -0.1, 0.55}};
  }
};

// A 190 degree equidistant-like fisheye.
template <typename S>
struct CameraFor<conica::KannalaBrandt4<S>> {
  static CalibCamera get() {
    return {{380, 381, 650, 480, 0.02, -0.01, 0.003, -0.0005},
            1296,
            966,
            {},
            {360, 400, 640, 490, 0.0, 0.0, 0.0, 0.0}};
  }
};

// A normal lens with barrel distortion: k1, k2, p1, p2, k3 free and the
// rational k4..k6 fixed at zero, as OpenCV does without CALIB_RATIONAL_MODEL.
template <typename S>
struct CameraFor<conica::Pinhole<S>> {
  static CalibCamera get() {
    return {{900, 902, 650, 480, -0.28, 0.09, 6e-4, -4e-4, -0.01, 0, 0, 0},
            1296,
            966,
            {"k4", "k5", "k6"},
            {860, 940, 640, 490, 0, 0, 0, 0, 0, 0, 0, 0}};
  }
};

}  // namespace conica_calib_test
