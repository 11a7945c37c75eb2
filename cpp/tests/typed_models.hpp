// cpp/tests/typed_models.hpp — the registry as GoogleTest type lists, shared
// by every typed suite (models, calibration, geometry).
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "conica/registry.hpp"

namespace conica_test {

/// Every registered model, double precision: the typed suites run over it.
using ModelTypes = conica::Models::Apply<::testing::Types, double>;

/// Typed-test names from the registry ("eucm", "ucm", ...).
struct ModelName {
  template <typename Model>
  static std::string GetName(int) {
    return Model::kName;
  }
};

}  // namespace conica_test
