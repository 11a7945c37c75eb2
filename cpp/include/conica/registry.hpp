// conica/registry.hpp — the one list of camera models.
//
// How to add a model:
//   1. Write models/NAME.hpp: a class template on the scalar with kNumParams,
//      kName, kClassName, kParamNames, params_valid, valid, project and
//      unproject (see models/eucm.hpp for the contract).
//   2. Add one line `Entry<Model, id>` to `Models` below, with a new id.
// The variant type, the Python bindings and the typed tests (C++ and Python)
// are generated from this list. Ids are persisted: never reuse or renumber.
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

using Models = ModelList<            //
    Entry<EUCM, 1>,                  //
    Entry<UCM, 2>,                   //
    Entry<UCMD, 3>,                  //
    Entry<DoubleSphere, 4>,          //
    Entry<KannalaBrandt4, 5>,        //
    Entry<Pinhole, 6>>;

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
