// cpp/tests/calib/calib_cameras.hpp — one camera per registered model to
// calibrate in the solver tests, from the "solver" entry of each model in
// tests/fixtures/models.json (which tests/calib/test_solver.py reads too):
// its true parameters, its image size, the parameters a calibration of it
// holds fixed, and how far from the truth the solver's start is.
#pragma once

#include <string>
#include <vector>

#include "../fixtures.hpp"

namespace conica_calib_test {

struct CalibCamera {
  std::vector<double> truth;
  int width = 0, height = 0;
  std::vector<std::string> fixed;  ///< held at the truth
  std::vector<double> start;       ///< the perturbed start of the solve
};

/// The solver camera of the model registered as `model`.
inline CalibCamera calib_camera(const std::string& model) {
  const conica_test::fixtures::Json& c = conica_test::fixtures::model(model)["solver"];
  return {c["truth"].numbers(), c["size"][0].integer(), c["size"][1].integer(), c["fixed"].strings(),
          c["start"].numbers()};
}

/// CameraFor<Camera>::get(): the solver camera of Camera's model.
template <typename Camera>
struct CameraFor {
  static CalibCamera get() { return calib_camera(Camera::kName); }
};

}  // namespace conica_calib_test
