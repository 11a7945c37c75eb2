// cpp/tests/calib/calib_test_support.hpp — what the solver tests share: the
// typed-test list from the registry and a model rebound to another scalar.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "conica/conica.hpp"
#include "../typed_models.hpp"

namespace conica_calib_test {

using conica_test::ModelTypes;

using conica_test::ModelName;

using conica::WithScalar;

template <typename Camera>
typename Camera::Params to_params(const std::vector<double>& v) {
  typename Camera::Params p;
  for (int i = 0; i < Camera::kNumParams; ++i) p[i] = typename Camera::Scalar(v[i]);
  return p;
}

}  // namespace conica_calib_test
