// The model-name boundary of the solver: dispatches once over the registry.
#include "conica/calib/solve.hpp"

#include <optional>
#include <stdexcept>

#include "conica/registry.hpp"
#include "solve_model.hpp"

namespace conica::calib {

CalibrationResult solve_calibration(std::string_view model, const std::vector<double>& params,
                                    const Target& target, const std::vector<Observation>& observations,
                                    const std::vector<Pose>& poses, const SolverOptions& options) {
  std::optional<CalibrationResult> result;
  std::string registered;
  Models::for_each([&](auto entry) {
    using Camera = typename decltype(entry)::template Model<double>;
    registered += (registered.empty() ? "" : ", ") + std::string(Camera::kName);
    if (model == Camera::kName) result = detail::solve_model<Camera>(params, target, observations, poses, options);
  });
  if (!result) {
    throw std::invalid_argument("unknown camera model '" + std::string(model) + "' (registered: " + registered + ")");
  }
  return *std::move(result);
}

}  // namespace conica::calib
