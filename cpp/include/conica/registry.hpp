// conica/registry.hpp — the one list of camera models.
//
// How to add a model (these places and no others; docs/models.md, "Adding a
// model", says the same):
//   1. Write models/NAME.hpp, a class template on the scalar (models/eucm.hpp
//      is the contract): kName, kClassName, kNumParams, kParamNames,
//      kLowerBounds / kUpperBounds; the per-model facts kNeutralShape,
//      kDefaultFixed, kHeldIfUnobservable, kMaxFitAngle and seed_from_eucm; params_valid, one
//      `valid` predicate, project and unproject with their Jacobians; a model
//      with many parameters some data leave free also declares its prior
//      (kNumPriorResiduals and prior_residuals, models/eucm_spline.hpp), which
//      every calibration adds to its solve (HasPrior below).
//   2. Include it below and add one line `Entry<Model, id>` to `Models`, with
//      a new id.
//   3. Give the model its entry in tests/fixtures/models.json (samples,
//      out-of-domain values, the solver's camera, golden values derived by
//      hand with their derivation).
//   4. Document it: docs/models.md (the table and a section),
//      docs/conventions.md (the parameter table), README.md (the models table).
// The variant type, the Python class and its attributes, the calibration's
// start and default fixed parameters, and the typed tests (C++ and Python)
// all follow from this list. Ids are persisted: never reuse or renumber.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

#include "conica/models/double_sphere.hpp"
#include "conica/models/eucm.hpp"
#include "conica/models/eucm_spline.hpp"
#include "conica/models/eucmt.hpp"
#include "conica/models/fov.hpp"
#include "conica/models/kannala_brandt.hpp"
#include "conica/models/pinhole.hpp"
#include "conica/models/ucm.hpp"
#include "conica/models/ucmd.hpp"

namespace conica {

/// A registry line: the model's class template and its stable id.
template <template <typename> class ModelT, int Id>
struct Entry {
  template <typename Scalar>
  using Model = ModelT<Scalar>;
  static constexpr int kId = Id;
};

template <typename... Entries>
struct ModelList {
  static constexpr std::size_t kSize = sizeof...(Entries);

  /// L<Model<Scalar>...>, e.g. std::variant or ::testing::Types.
  template <template <typename...> class L, typename Scalar>
  using Apply = L<typename Entries::template Model<Scalar>...>;

  /// Calls f(Entry{}) for every registry line, in order.
  template <typename F>
  static void for_each(F&& f) {
    (f(Entries{}), ...);
  }
};

using Models = ModelList<      //
    Entry<EUCM, 1>,            //
    Entry<UCM, 2>,             //
    Entry<UCMD, 3>,            //
    Entry<DoubleSphere, 4>,    //
    Entry<KannalaBrandt4, 5>,  //
    Entry<Pinhole, 6>,         //
    Entry<FOV, 7>,             //
    Entry<SplinedEUCM, 8>,     //
    Entry<EUCMT, 9>>;

/// Whether a model declares a prior on its parameters (kNumPriorResiduals
/// and prior_residuals, the registry's recipe).
template <typename Camera, typename = void>
struct HasPrior : std::false_type {};
template <typename Camera>
struct HasPrior<Camera, std::void_t<decltype(Camera::kNumPriorResiduals)>> : std::true_type {};

/// The same model on another scalar: WithScalar<EUCM<double>, ceres::Jet<...>>
/// is EUCM<ceres::Jet<...>>.
template <typename Model, typename S>
struct RebindScalar;
template <template <typename> class ModelT, typename T, typename S>
struct RebindScalar<ModelT<T>, S> {
  using type = ModelT<S>;
};
template <typename Model, typename S>
using WithScalar = typename RebindScalar<Model, S>::type;

/// Any registered camera; dispatch with std::visit at API boundaries, and
/// call the model templates directly in inner loops.
template <typename Scalar = double>
using AnyCamera = Models::Apply<std::variant, Scalar>;

/// The camera of the registered model `name` with `params` in its order.
/// Throws std::invalid_argument for an unknown name, a wrong parameter count
/// or a value outside the model's domain.
inline AnyCamera<double> make_camera(std::string_view name, const std::vector<double>& params) {
  std::variant<std::monostate, AnyCamera<double>> out;
  Models::for_each([&](auto entry) {
    using Camera = typename decltype(entry)::template Model<double>;
    if (name != Camera::kName) return;
    if (params.size() != static_cast<std::size_t>(Camera::kNumParams)) {
      throw std::invalid_argument(std::string(name) + " takes " + std::to_string(Camera::kNumParams) +
                                  " parameters, got " + std::to_string(params.size()));
    }
    typename Camera::Params p;
    for (int i = 0; i < Camera::kNumParams; ++i) p[i] = params[i];
    std::string why;
    if (!Camera::params_valid(p, &why)) throw std::invalid_argument(std::string(name) + ": " + why);
    out = AnyCamera<double>(Camera(p));
  });
  if (out.index() == 0) throw std::invalid_argument("unknown camera model '" + std::string(name) + "'");
  return std::get<1>(std::move(out));
}

}  // namespace conica
