// cpp/tests/calib/calib_test_support.hpp — what the solver tests share: the
// typed-test list from the registry and a model rebound to another scalar.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "conica/conica.hpp"

namespace conica_calib_test {

/// Every registered model, double precision.
using ModelTypes = conica::Models::Apply<::testing::Types, double>;

struct ModelName {
  template <typename Model>
  static std::string GetName(int) {
    return Model::kName;
  }
};

/// WithScalar<EUCM<double>, Jet> is EUCM<Jet>.
template <typename Model, typename S>
struct Rebind;
template <template <typename> class ModelT, typename T, typename S>
struct Rebind<ModelT<T>, S> {
  using type = ModelT<S>;
};
template <typename Model, typename S>
using WithScalar = typename Rebind<Model, S>::type;

template <typename Camera>
typename Camera::Params to_params(const std::vector<double>& v) {
  typename Camera::Params p;
  for (int i = 0; i < Camera::kNumParams; ++i) p[i] = typename Camera::Scalar(v[i]);
  return p;
}

}  // namespace conica_calib_test
