// cpp/tests/model_samples.hpp — what the property tests take from
// tests/fixtures/models.json (fixtures.hpp): each model's sample parameter
// sets, its out-of-domain values and its golden values. The sources of the
// values are written beside them in the file.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "fixtures.hpp"

namespace conica_test {

struct Sample {
  std::string name;
  std::vector<double> params;  // in the model's parameter order
  int width, height;
  bool sees_past_90;  // the valid region holds rays more than 90 deg off the optical axis
};

/// The samples of the model registered as `model`.
inline std::vector<Sample> samples_of(const std::string& model) {
  const fixtures::Json& list = fixtures::model(model)["samples"];
  std::vector<Sample> out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const fixtures::Json& s = list[i];
    out.push_back({s["name"].string(), s["params"].numbers(), s["size"][0].integer(), s["size"][1].integer(),
                   s["past_90"].boolean()});
  }
  if (out.empty()) throw std::runtime_error("no samples of " + model + " in " + CONICA_TEST_FIXTURES);
  return out;
}

/// SamplesOf<Model>::get(): the samples of one model, for any scalar type.
template <typename Model>
struct SamplesOf {
  static std::vector<Sample> get() { return samples_of(Model::kName); }
};

/// A parameter and a value outside the model's domain.
struct OutOfDomain {
  std::string param;
  double value;
};

/// The values every model rejects, then those of `model`.
inline std::vector<OutOfDomain> out_of_domain_of(const std::string& model) {
  std::vector<OutOfDomain> out;
  for (const fixtures::Json* list :
       {&fixtures::document()["common_out_of_domain"], &fixtures::model(model)["out_of_domain"]}) {
    for (std::size_t i = 0; i < list->size(); ++i) {
      out.push_back({(*list)[i]["param"].string(), (*list)[i]["value"].number()});
    }
  }
  return out;
}

/// A point and its pixel derived by hand from the model's equations.
struct GoldenPoint {
  std::string name;
  std::vector<double> params;
  Eigen::Vector3d X;
  Eigen::Vector2d uv;
};

inline std::vector<GoldenPoint> golden_of(const std::string& model) {
  const fixtures::Json& list = fixtures::model(model)["golden"];
  std::vector<GoldenPoint> out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const fixtures::Json& g = list[i];
    const std::vector<double> X = g["X"].numbers(), uv = g["uv"].numbers();
    if (X.size() != 3 || uv.size() != 2) throw std::runtime_error(g.where + ": X needs 3 values and uv 2");
    out.push_back(
        {g["name"].string(), g["params"].numbers(), Eigen::Vector3d(X[0], X[1], X[2]), Eigen::Vector2d(uv[0], uv[1])});
  }
  return out;
}

}  // namespace conica_test
